# The library: model, kinematics, dynamics, plant, trajectories, tension distribution,
# controllers, simulation. Every .cpp under src/ belongs to it.
file(GLOB CDPR_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cdpr_core STATIC ${CDPR_CORE_SOURCES})
target_include_directories(cdpr_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cdpr_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Ceres::ceres
                      OpenMP::OpenMP_CXX)
target_compile_options(cdpr_core PRIVATE ${CDPR_WARNINGS})
target_compile_definitions(cdpr_core PUBLIC CDPR_GIT_COMMIT="${CDPR_GIT_COMMIT}"
                           CDPR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
