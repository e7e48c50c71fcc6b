#include "cdpr/dynamics/plant.hpp"

namespace cdpr {

PlantState PlantState::at_rest(const Pose& pose) {
  PlantState s;
  s.p_world = pose.p_world;
  s.q_world_platform = Quat(pose.R_world_platform).normalized();
  return s;
}

StateVec pack(const PlantState& s) {
  StateVec x;
  x.segment<3>(0) = s.p_world;
  x[3] = s.q_world_platform.w();
  x.segment<3>(4) = s.q_world_platform.vec();
  x.segment<3>(7) = s.v_world;
  x.segment<3>(10) = s.w_world;
  return x;
}

PlantState unpack(const StateVec& x) {
  PlantState s;
  s.p_world = x.segment<3>(0);
  s.q_world_platform = Quat(x[3], x[4], x[5], x[6]).normalized();
  s.v_world = x.segment<3>(7);
  s.w_world = x.segment<3>(10);
  return s;
}

void Plant::derivative(const StateVec& x, const VecM& tensions_N, const Vec6& w_d, DynamicsData& d,
                       StateVec& dx, bool kinematics_ready) const {
  const PlantState s = unpack(x);
  derivative(x, s.pose(), s.twist(), tensions_N, w_d, d, dx, kinematics_ready);
}

void Plant::derivative(const StateVec& x, const Pose& pose, const Vec6& xdot,
                       const VecM& tensions_N, const Vec6& w_d, DynamicsData& d, StateVec& dx,
                       bool kinematics_ready) const {
  if (kinematics_ready)
    compute_dynamics_given_kinematics(*robot_, cables_, pose, xdot, d);
  else
    compute_dynamics(*robot_, cables_, pose, xdot, d);
  const Vec6 xddot = forward_dynamics(d, tensions_N, w_d);
  dx.segment<3>(0) = xdot.head<3>();
  // qdot = 1/2 [0; w] (x) q for a world-frame angular velocity w.
  const double qw = x[3];
  const Vec3 qv = x.segment<3>(4);
  const Vec3 w = xdot.tail<3>();
  dx[3] = -0.5 * w.dot(qv);
  dx.segment<3>(4) = 0.5 * (qw * w + w.cross(qv));
  dx.segment<3>(7) = xddot.head<3>();
  dx.segment<3>(10) = xddot.tail<3>();
}

void Plant::derivative(const StateVec& x, const Pose& pose, const Vec6& twist,
                       const DriveStateVec& z, const CableDrives& drives, const VecM& u,
                       const VecM& lddot_ref, const Vec6& w_d, DynamicsData& d, StateVec& dx,
                       DriveStateVec& dz, VecM& tensions_N, VecM& motor_forces_N,
                       bool kinematics_ready) const {
  if (!kinematics_ready) inverse_kinematics(*robot_, pose, d.kin);
  if (drives.model().sag) {
    Vec6 w_cables;
    drives.catenary_wrench(d.kin, u, z, w_cables, tensions_N);
    if (drives.state_size() > 0) {
      drives.motor_forces(u, lddot_ref, motor_forces_N);
      drives.drum_rates(tensions_N, motor_forces_N, z, dz);
    } else {
      dz.resize(0);
      motor_forces_N = tensions_N;
    }
    const VecM none = VecM::Zero(robot_->num_cables());
    derivative(x, pose, twist, none, w_d + w_cables, d, dx, true);
    return;
  }
  const VecM Ldot = d.kin.J * twist;
  drives.tensions(d.kin.L, Ldot, z, tensions_N);
  drives.motor_forces(u, lddot_ref, motor_forces_N);
  drives.drum_rates(tensions_N, motor_forces_N, z, dz);
  derivative(x, pose, twist, tensions_N, w_d, d, dx, true);
}

}  // namespace cdpr
