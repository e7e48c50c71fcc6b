# One Google Benchmark program per file bench/bench_*.cpp.
file(GLOB CDPR_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${CDPR_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  # bench_python embeds the interpreter and imports the package: only with both.
  if(name STREQUAL "bench_python" AND NOT (CDPR_PYTHON_ENABLED AND CDPR_PYTHON_EMBED))
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE cdpr_core benchmark::benchmark)
  target_compile_options(${name} PRIVATE ${CDPR_WARNINGS})
  # For benchmarks that read a robot file of the repository (bench_workspace).
  target_compile_definitions(${name} PRIVATE CDPR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(name STREQUAL "bench_python")
    # Its own main() (the interpreter must outlive the benchmarks); the build tree's package.
    target_link_libraries(${name} PRIVATE pybind11::embed)
    target_compile_definitions(${name} PRIVATE CDPR_PYTHON_DIR="${CMAKE_BINARY_DIR}/python")
    add_dependencies(${name} _cdpr)
  else()
    target_link_libraries(${name} PRIVATE benchmark::benchmark_main)
  endif()
endforeach()
