# The sanitizer build: the runtime options of every test (and of the programs the tests start),
# set in CTest's environment. Reports go to files in sanitizer-reports/ of the build (as well as
# failing the process), so scripts/sanitize.sh can check that there were none even where a test
# expects a child process to fail.
if(CDPR_SANITIZE)
  set(reports ${CMAKE_BINARY_DIR}/sanitizer-reports/report)
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/sanitizer_env.cmake CONTENT "\
file(MAKE_DIRECTORY \"${CMAKE_BINARY_DIR}/sanitizer-reports\")
set(ENV{ASAN_OPTIONS} \"halt_on_error=1:detect_leaks=1:check_initialization_order=1:fast_unwind_on_malloc=0:log_path=${reports}\")
set(ENV{UBSAN_OPTIONS} \"halt_on_error=1:print_stacktrace=1:log_path=${reports}\")
set(ENV{LSAN_OPTIONS} \"suppressions=${CMAKE_CURRENT_SOURCE_DIR}/sanitizer/lsan.supp:print_suppressions=0\")
set(ENV{OMPI_MCA_mca_base_component_disable_dlclose} 1)
")
  # OpenMPI is built without frame pointers and unloads its plugins (mca_*.so) before
  # LeakSanitizer runs at exit: with the fast unwinder its leaks have one-frame, unsymbolised
  # stacks that no module suppression matches. The slow unwinder (fast_unwind_on_malloc=0) and
  # plugins kept loaded give full stacks through libmpi, so tests/sanitizer/lsan.supp applies.
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/sanitizer_env.cmake)
endif()

# One test executable per file tests/test_*.cpp; each is registered with CTest through
# gtest_discover_tests so that `ctest` reports every case.
include(GoogleTest)
file(GLOB CDPR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${CDPR_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  # The allocation test defines malloc/free itself, which AddressSanitizer also intercepts.
  if(CDPR_SANITIZE AND name STREQUAL "test_allocation")
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE cdpr_studies GTest::gtest GTest::gtest_main)
  # The study runner's internal headers (studies/src/, not installed), which some tests check.
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/studies/src)
  add_dependencies(${name} cdpr)
  target_compile_options(${name} PRIVATE ${CDPR_WARNINGS})
  target_compile_definitions(${name} PRIVATE CDPR_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CDPR_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
                             CDPR_CLI="$<TARGET_FILE:cdpr>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The hostile-input suite (tests/hostile/): one executable over every area's table of cases.
file(GLOB CDPR_HOSTILE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hostile/*.cpp)
add_executable(test_hostile ${CDPR_HOSTILE_SOURCES})
target_link_libraries(test_hostile PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
add_dependencies(test_hostile cdpr)
target_compile_options(test_hostile PRIVATE ${CDPR_WARNINGS})
target_compile_definitions(test_hostile PRIVATE CDPR_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CDPR_CLI="$<TARGET_FILE:cdpr>")
if(CDPR_SANITIZE)
  target_compile_definitions(test_hostile PRIVATE CDPR_SANITIZED=1)
endif()
gtest_discover_tests(test_hostile DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# The plot scripts, on a small synthetic study (Debian's system Python has matplotlib).
# One CTest test per test class, so that `ctest -j` runs them side by side.
foreach(cls PaperFiguresTest StudyPlotsTest RateStabilityTest StabilityPlotsTest RealisticTest
            WorkspaceMapsTest RobotViewTest RobustnessTest)
  add_test(NAME plots.${cls} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plots/test_plots.py ${cls})
  set_tests_properties(plots.${cls} PROPERTIES TIMEOUT 900)
endforeach()

# Every result figure the docs quote (docs/FINDINGS.md, docs/PERFORMANCE.md, ...), against the committed files in results/ (no build needed).
add_test(NAME readme COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme/test_readme_numbers.py)

# Every ```sh command block of README.md and docs/TUTORIAL.md runs and succeeds.
# A build without the Python module (the sanitizer build) skips the blocks that import it.
if(CDPR_PYTHON_ENABLED)
  set(cdpr_readme_python "")
else()
  set(cdpr_readme_python --skip-python)
endif()
add_test(NAME readme_commands COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme/test_readme_commands.py ${CMAKE_BINARY_DIR} ${cdpr_readme_python})
set_tests_properties(readme_commands PROPERTIES TIMEOUT 900)

# results/VERDICTS.md is what scripts/verdicts.py makes of the committed study outputs.
add_test(NAME verdicts COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/verdicts.py --check)

# scripts/bench_compare.py, the benchmark regression record's comparison, on synthetic records.
add_test(NAME bench_compare COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench/test_bench_compare.py)

# The fuzz targets' replay test (and with CDPR_FUZZ the libFuzzer harnesses).
add_subdirectory(fuzz)
