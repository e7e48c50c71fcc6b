// Inverse kinematics, the Jacobian of paper eq. 5, and the structure matrix.
#pragma once

#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/types.hpp"

namespace cdpr {

/// Scratch and results of inverse kinematics at one pose. Sized from the model once; reuse it
/// (one per thread), no allocation afterwards.
struct KinematicsData {
  explicit KinematicsData(const RobotModel& robot);
  Mat3M E;     ///< 3 x m, E_i = R b_i (world)
  Mat3M l;     ///< 3 x m, the free segment l_i = p + E_i - C_i
  VecM L;      ///< m, cable lengths (m): |l_i|, plus the arc on the pulley if there is one
  Mat3M s;     ///< 3 x m, unit vectors s_i = l_i / |l_i| (C_i -> B_i)
  MatM6 J;     ///< m x 6, row i = [s_i^T, (E_i x s_i)^T], so Ldot = J xdot
  Mat3M exit;  ///< 3 x m, C_i, where cable i leaves its pulley; a_i (set once) without one
};

/// Fills E, l, L, s and J of `d` at `pose` (and `exit` for cables with a pulley,
/// docs/MODEL.md §Pulleys).
void inverse_kinematics(const RobotModel& robot, const Pose& pose, KinematicsData& d);

/// Cable lengths only (m).
VecM cable_lengths(const RobotModel& robot, const Pose& pose);

/// Structure matrix W = -J^T (6 x m): the cables' wrench on the platform is W t.
inline Mat6M structure_matrix(const KinematicsData& d) { return -d.J.transpose(); }

/// Velocity of the platform anchors in the world, v_Bi = v + w x E_i (3 x m).
Mat3M anchor_velocities(const KinematicsData& d, const Vec6& twist);

}  // namespace cdpr
