// The headers of the control path (controller, plant, kinematics, tension distribution,
// trajectory evaluation, disturbances, the pose estimator) must not pull in a JSON library: they
// are what a real-time controller build includes. nlohmann/json.hpp defines
// INCLUDE_NLOHMANN_JSON_HPP_; if any of these headers includes it, this file does not compile and
// the build fails.
#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/disturbance.hpp"
#include "cdpr/dynamics/plant.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/kinematics/pulley.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/sim/estimator.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "cdpr/trajectory/trajectory.hpp"
#include "cdpr/workspace/interference.hpp"

#if defined(INCLUDE_NLOHMANN_JSON_HPP_) || defined(NLOHMANN_JSON_VERSION_MAJOR)
#error "a control-path header includes nlohmann/json.hpp"
#endif

#include <gtest/gtest.h>

TEST(RealtimeHeaders, IncludeNoJson) {
  // The check is the #error above; at run time, confirm the controller family is reachable
  // through these headers alone.
  EXPECT_FALSE(cdpr::controller_registry().names().empty());
}
