// What the encoders and the pose sensor report from the true state, without noise: shared by the
// simulator and the stability analysis so that both close the same loop.
#pragma once

#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/plant.hpp"
#include "cdpr/kinematics/kinematics.hpp"

namespace cdpr::detail {

inline void measure_exact(const RobotModel& truth, const PlantState& s, KinematicsData& kin,
                          Measurement& y) {
  y.pose = s.pose();
  y.twist = s.twist();
  inverse_kinematics(truth, y.pose, kin);
  y.L = kin.L;
  y.Ldot.noalias() = kin.J * y.twist;
}

}  // namespace cdpr::detail
