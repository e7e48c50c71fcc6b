# The study runner (a library, so tests can use it) and the command-line program `cdpr`.
set(CDPR_STUDIES_SOURCES
    src/study_spec.cpp src/study_journal.cpp src/study_runner.cpp src/study_mpi.cpp src/study_shards.cpp
    src/study_provenance.cpp src/study_interrupt.cpp src/study_folder.cpp src/progress.cpp src/study_tables.cpp
    src/study_feasibility.cpp src/study_schedule.cpp src/study_preflight.cpp)
if(CDPR_FUZZ)
  # The fuzz harnesses read specs, nothing runs (core/CMakeLists.txt).
  set(CDPR_STUDIES_SOURCES src/study_spec.cpp src/study_provenance.cpp src/study_feasibility.cpp)
endif()
add_library(cdpr_studies STATIC ${CDPR_STUDIES_SOURCES})
# Installed as cdpr::studies. Its public headers are in include/cdpr/studies/, the layout they
# are installed in (cmake/install.cmake), so a program includes <cdpr/studies/study.hpp> the
# same way against the source tree or an install; the headers of src/ are internal.
target_include_directories(cdpr_studies PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
set_target_properties(cdpr_studies PROPERTIES EXPORT_NAME studies)
target_link_libraries(cdpr_studies PUBLIC cdpr_core)
target_compile_options(cdpr_studies PRIVATE ${CDPR_WARNINGS})

# MPI is optional: with it, `mpirun -np N cdpr study SPEC` spreads the runs over the ranks;
# without it, the program builds the same and `study` (and --shard, merge) works.
option(CDPR_WITH_MPI "Build the MPI study runner when MPI is found" ON)
set(CDPR_MPI_ENABLED OFF)
if(CDPR_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    set(CDPR_MPI_ENABLED ON)
    target_compile_definitions(cdpr_studies PUBLIC CDPR_WITH_MPI)
    target_link_libraries(cdpr_studies PUBLIC MPI::MPI_CXX)
    message(STATUS "cdpr: MPI study runner enabled (${MPIEXEC_EXECUTABLE})")
  else()
    message(STATUS "cdpr: MPI not found; the study runner is single-process (shards still work)")
  endif()
endif()

file(GLOB CDPR_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/cli.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/cmd_*.cpp)
# Command-line parsing: CLI11 (header-only, Debian libcli11-dev).
find_package(CLI11 CONFIG REQUIRED)
# XML of imported robot models (cdpr robot import --from caspr): tinyxml2 (Debian libtinyxml2-dev).
find_path(CDPR_TINYXML2_INCLUDE_DIR tinyxml2.h REQUIRED)
find_library(CDPR_TINYXML2_LIBRARY NAMES tinyxml2 REQUIRED)
add_executable(cdpr ${CDPR_APP_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/src/caspr_import.cpp)
target_include_directories(cdpr SYSTEM PRIVATE ${CDPR_TINYXML2_INCLUDE_DIR})
target_link_libraries(cdpr PRIVATE cdpr_studies CLI11::CLI11 ${CDPR_TINYXML2_LIBRARY})
target_compile_options(cdpr PRIVATE ${CDPR_WARNINGS})

# The MPI cases of tests/test_shards.cpp exist only when MPI was found and mpirun exists. The
# test targets are made later (tests/), so the definition is added at the end of the top-level
# directory.
function(cdpr_study_mpi_tests)
  if(TARGET test_shards AND CDPR_MPI_ENABLED AND MPIEXEC_EXECUTABLE AND EXISTS "${MPIEXEC_EXECUTABLE}")
    target_compile_definitions(test_shards PRIVATE CDPR_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
endfunction()
set(CDPR_MPI_ENABLED ${CDPR_MPI_ENABLED} PARENT_SCOPE)
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL cdpr_study_mpi_tests)
