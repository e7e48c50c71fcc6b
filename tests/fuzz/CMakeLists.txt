# Fuzzing of the input readers (tests/fuzz/fuzz_targets.hpp). With CDPR_FUZZ (clang): one
# libFuzzer program per reader, fuzz_<name>, run by scripts/fuzz.sh. In the normal and sanitizer
# builds: test_fuzz_replay, which runs the same targets on the seed corpus and on every saved
# regression input (tests/fuzz/corpus/<name>/, tests/fuzz/regressions/<name>/).
set(CDPR_FUZZ_NAMES robot scenario study_spec trajectory_csv ident_log)

add_library(cdpr_fuzz_targets STATIC fuzz_targets.cpp)
target_link_libraries(cdpr_fuzz_targets PUBLIC cdpr_studies)
target_include_directories(cdpr_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(cdpr_fuzz_targets PRIVATE CDPR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(cdpr_fuzz_targets PRIVATE ${CDPR_WARNINGS})

if(CDPR_FUZZ)
  foreach(name ${CDPR_FUZZ_NAMES})
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE cdpr_fuzz_targets)
    target_compile_options(fuzz_${name} PRIVATE ${CDPR_WARNINGS})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
  add_custom_target(fuzz_all)
  list(TRANSFORM CDPR_FUZZ_NAMES PREPEND fuzz_ OUTPUT_VARIABLE fuzz_targets)
  add_dependencies(fuzz_all ${fuzz_targets})
elseif(CDPR_BUILD_TESTS)
  add_executable(test_fuzz_replay test_fuzz_replay.cpp)
  target_link_libraries(test_fuzz_replay PRIVATE cdpr_fuzz_targets GTest::gtest GTest::gtest_main)
  target_compile_options(test_fuzz_replay PRIVATE ${CDPR_WARNINGS})
  target_compile_definitions(test_fuzz_replay PRIVATE CDPR_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  gtest_discover_tests(test_fuzz_replay DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()
