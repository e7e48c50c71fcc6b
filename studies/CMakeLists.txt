# The study runner (a library, so tests can use it) and the command-line program `cdpr`.
add_library(cdpr_studies STATIC src/study.cpp src/study_tables.cpp)
target_include_directories(cdpr_studies PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cdpr_studies PUBLIC cdpr_core)
target_compile_options(cdpr_studies PRIVATE ${CDPR_WARNINGS})

file(GLOB CDPR_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/cli.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/cmd_*.cpp)
add_executable(cdpr ${CDPR_APP_SOURCES})
target_link_libraries(cdpr PRIVATE cdpr_studies)
target_compile_options(cdpr PRIVATE ${CDPR_WARNINGS})
