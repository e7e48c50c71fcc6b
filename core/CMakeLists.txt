# The library, one folder per concept (core/include/cdpr/<concept>/, core/src/<concept>/):
# model, kinematics, dynamics, tension, workspace, trajectory, control, sim, ident, io.
# Every .cpp under src/ belongs to it.
file(GLOB_RECURSE CDPR_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)

# The git commit lives in one generated file, rewritten only when it changes.
set(CDPR_BUILD_INFO ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp)
add_custom_target(cdpr_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${CDPR_BUILD_INFO}
          -P ${CMAKE_SOURCE_DIR}/cmake/write_build_info.cmake
  BYPRODUCTS ${CDPR_BUILD_INFO}
  COMMENT "cdpr: git commit into build_info.cpp")

add_library(cdpr_core STATIC ${CDPR_CORE_SOURCES} ${CDPR_BUILD_INFO})
add_dependencies(cdpr_core cdpr_build_info)
target_include_directories(cdpr_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:include>)
target_link_libraries(cdpr_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Ceres::ceres
                      OpenMP::OpenMP_CXX)
target_compile_options(cdpr_core PRIVATE ${CDPR_WARNINGS})
