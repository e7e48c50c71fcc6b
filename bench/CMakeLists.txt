# One Google Benchmark program per file bench/bench_*.cpp.
file(GLOB CDPR_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${CDPR_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE cdpr_core benchmark::benchmark benchmark::benchmark_main)
  target_compile_options(${name} PRIVATE ${CDPR_WARNINGS})
  # For benchmarks that read a robot file of the repository (bench_workspace).
  target_compile_definitions(${name} PRIVATE CDPR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endforeach()
