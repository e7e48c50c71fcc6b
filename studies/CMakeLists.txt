# The command-line program `cdpr` (all subcommands) and the study runner.
file(GLOB CDPR_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_executable(cdpr ${CDPR_APP_SOURCES})
target_link_libraries(cdpr PRIVATE cdpr_core)
target_compile_options(cdpr PRIVATE ${CDPR_WARNINGS})
