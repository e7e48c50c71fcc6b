# A program outside the cdpr source tree: it finds the installed library, adds its own
# controller and runs a study with it. Build against an install prefix:
#   cmake -S examples/custom_controller -B /tmp/ex -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build /tmp/ex && /tmp/ex/cdpr_custom_controller examples/custom_controller/pid_study.json /tmp/ex/out
cmake_minimum_required(VERSION 3.20)
project(cdpr_custom_controller LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(cdpr REQUIRED)

add_executable(cdpr_custom_controller main.cpp pid_controller.cpp)
target_link_libraries(cdpr_custom_controller PRIVATE cdpr::core cdpr::studies)
target_compile_options(cdpr_custom_controller PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                       -Wconversion -Wno-sign-conversion)

enable_testing()
add_test(NAME custom_controller
         COMMAND cdpr_custom_controller ${CMAKE_CURRENT_SOURCE_DIR}/pid_study.json
                 ${CMAKE_CURRENT_BINARY_DIR}/out)
