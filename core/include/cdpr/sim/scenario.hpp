// A complete simulation set-up: plant robot, controller and its model, trajectory, plant and
// simulator options. The unit the study runner sweeps over. Read from JSON by
// cdpr/io/scenario_json.hpp.
#pragma once

#include <cstdint>
#include <memory>

#include "cdpr/control/controller.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/sim/options.hpp"
#include "cdpr/trajectory/trajectory.hpp"

namespace cdpr {

/// A complete, validated simulation set-up. The models and trajectory are shared read-only.
struct Scenario {
  std::shared_ptr<const RobotModel> plant_robot;       ///< the "true" robot
  std::shared_ptr<const RobotModel> controller_robot;  ///< the controller's model
  ControllerConfig controller;
  std::shared_ptr<const Trajectory> trajectory;
  PlantOptions plant;
  SimOptions sim;
};

/// The controller's model: `truth` with the mismatch of controller.model applied. Anchor
/// errors are seeded Gaussian offsets (sigma anchor_error_m per axis) of the frame anchors.
RobotParams perturb_params(const RobotParams& truth, double mass_scale, double inertia_scale,
                           double density_scale, double anchor_error_m, std::uint64_t seed);

}  // namespace cdpr
