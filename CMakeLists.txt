cmake_minimum_required(VERSION 3.20)
project(kntu_cdrpm VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CDPR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CDPR_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(CDPR_BUILD_TESTS "Build the unit tests" ON)
option(CDPR_FUZZ "Build the libFuzzer harnesses of tests/fuzz/ (clang; see scripts/fuzz.sh)" OFF)
option(CDPR_INSTALL "Generate the install rules (headers, libraries, cdpr, package config)" ON)
# Off by default: the committed results must come out of a build that any x86-64 machine makes
# the same way. -march=native changes the instruction selection (FMA contraction), hence the
# last bits of a run, so a native build's tables may differ from results/ at round-off.
option(CDPR_NATIVE "Compile for this machine's CPU (-march=native)" OFF)
option(CDPR_LTO "Link-time optimisation (interprocedural) of the library and the programs" OFF)
option(CDPR_PYTHON "Build the Python package cdpr (python/) when Python 3, numpy and pybind11 are found" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

set(CDPR_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wcast-align -Woverloaded-virtual -Wconversion -Wno-sign-conversion)
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O3)
endif()
if(CDPR_NATIVE)
  add_compile_options(-march=native)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # False positives of GCC 12 inside Eigen's AVX-512 packet code, not in this project's code:
    # -Wmaybe-uninitialized on the intrinsic headers' own `__Y = __Y` placeholders, and
    # -Warray-bounds on 8-wide loads of fixed-capacity vectors that the run-time size guards.
    add_compile_options(-Wno-maybe-uninitialized -Wno-array-bounds)
  endif()
  # Debian's Ceres package config names the static libceres.a, built for baseline x86-64. Linked
  # statically, its Eigen template instantiations (matrix-product packing and kernels, BDCSVD)
  # merge with this project's -march=native ones of the same name, and the two disagree on packet
  # sizes and blocking: the Ceres fits corrupt the heap. The shared libceres exports only the Ceres
  # API and keeps its Eigen code private, so link that instead.
  find_library(CDPR_CERES_SHARED NAMES libceres.so.3 libceres.so
               PATHS /usr/lib/x86_64-linux-gnu /usr/lib NO_DEFAULT_PATH)
  if(NOT CDPR_CERES_SHARED)
    message(FATAL_ERROR "CDPR_NATIVE: the shared libceres (libceres3) was not found; linking the "
                        "static one with -march=native corrupts the heap in the Ceres fits")
  endif()
  set_target_properties(Ceres::ceres PROPERTIES IMPORTED_LOCATION_RELEASE "${CDPR_CERES_SHARED}"
                                                IMPORTED_LOCATION "${CDPR_CERES_SHARED}")
endif()
if(CDPR_LTO)
  include(CheckIPOSupported)
  check_ipo_supported(RESULT cdpr_ipo_ok OUTPUT cdpr_ipo_msg)
  if(NOT cdpr_ipo_ok)
    message(FATAL_ERROR "CDPR_LTO: the compiler cannot do link-time optimisation: ${cdpr_ipo_msg}")
  endif()
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
endif()
if(CDPR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # libceres is not built with ASan: Eigen's hand-aligned allocations made in one and freed in the
  # other look like mismatched frees. glibc's malloc is 16-byte aligned, which Eigen needs here.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

if(CDPR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CDPR_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(CDPR_SANITIZE)
    message(FATAL_ERROR "CDPR_FUZZ already builds with ASan and UBSan; leave CDPR_SANITIZE off")
  endif()
  # Coverage instrumentation and the sanitizers everywhere; the harnesses add -fsanitize=fuzzer
  # (libFuzzer's main). -O1 with assertions on (Eigen's index checks are findings too).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -O1 -g)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)  # as for CDPR_SANITIZE
endif()

include(GNUInstallDirs)
# Before the libraries: the package needs them position-independent (cmake/python.cmake).
if(CDPR_PYTHON)
  include(cmake/python.cmake)
else()
  set(CDPR_PYTHON_ENABLED OFF)
endif()
add_subdirectory(core)
add_subdirectory(studies)
if(CDPR_INSTALL)
  include(cmake/install.cmake)
endif()
if(CDPR_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CDPR_PYTHON_ENABLED)
  add_subdirectory(python)
endif()
if(CDPR_FUZZ AND NOT CDPR_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()
if(CDPR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
