// The simulated robot ("true" model) and its state integration.
#pragma once

#include "cdpr/dynamics/cable_drive.hpp"
#include "cdpr/dynamics/dynamics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/types.hpp"

namespace cdpr {

/// Flat state for the integrator: [p (3), q = (w, x, y, z) (4), v (3), w (3)].
using StateVec = Eigen::Matrix<double, 13, 1>;

/// Platform state. The quaternion is ^A q_B; v and w are world-frame.
struct PlantState {
  Vec3 p_world = Vec3::Zero();
  Quat q_world_platform = Quat::Identity();
  Vec3 v_world = Vec3::Zero();
  Vec3 w_world = Vec3::Zero();

  Pose pose() const { return {p_world, q_world_platform.toRotationMatrix()}; }
  Vec6 twist() const {
    Vec6 x;
    x << v_world, w_world;
    return x;
  }
  static PlantState at_rest(const Pose& pose);
};

StateVec pack(const PlantState& s);
/// Unpacks and normalises the quaternion (RK4 stages are slightly off the unit sphere).
PlantState unpack(const StateVec& x);

/// The plant: rigid platform plus the chosen cable physics, with its own true model.
class Plant {
 public:
  Plant(const RobotModel& truth, CableOptions cables) : robot_(&truth), cables_(cables) {}
  const RobotModel& robot() const { return *robot_; }
  const CableOptions& cables() const { return cables_; }

  /// dx/dt at state x under tensions t (N) and disturbance wrench w_d. `d` is scratch and holds
  /// the dynamic terms and kinematics afterwards. The quaternion rate is 1/2 [0; w] (x) q,
  /// computed with the stage's own (unnormalised) q so RK4 keeps its order.
  /// With `kinematics_ready`, d.kin must already hold the inverse kinematics of the true robot
  /// at x (the simulator measures the cable lengths with it first).
  void derivative(const StateVec& x, const VecM& tensions_N, const Vec6& w_d, DynamicsData& d,
                  StateVec& dx, bool kinematics_ready = false) const;
  /// The same with x's pose and twist already unpacked (unpack(x).pose() and .twist(): the
  /// simulator has them from measuring x, and saves a second normalisation and rotation matrix).
  void derivative(const StateVec& x, const Pose& pose, const Vec6& twist, const VecM& tensions_N,
                  const Vec6& w_d, DynamicsData& d, StateVec& dx, bool kinematics_ready) const;

  /// With elastic cables on winches (cdpr/dynamics/cable_drive.hpp): the platform under the
  /// tensions of the cables' stretch, and the drums under those tensions and the motor forces
  /// for the applied command u. Writes dx, dz, the cable tensions and the motor forces.
  /// With `kinematics_ready`, d.kin holds the inverse kinematics at `pose`.
  void derivative(const StateVec& x, const Pose& pose, const Vec6& twist, const DriveStateVec& z,
                  const CableDrives& drives, const VecM& u, const VecM& lddot_ref, const Vec6& w_d,
                  DynamicsData& d, StateVec& dx, DriveStateVec& dz, VecM& tensions_N,
                  VecM& motor_forces_N, bool kinematics_ready) const;

 private:
  const RobotModel* robot_;
  CableOptions cables_;
};

/// One classical RK4 step of dx/dt = f(t, x) with f(t, x, dx) writing dx, then the quaternion
/// renormalised (a projection that keeps 4th order and keeps R on SO(3) to rounding).
template <class F>
void rk4_step(StateVec& x, double t, double h, F&& f) {
  StateVec k1, k2, k3, k4;
  f(t, x, k1);
  f(t + 0.5 * h, StateVec(x + 0.5 * h * k1), k2);
  f(t + 0.5 * h, StateVec(x + 0.5 * h * k2), k3);
  f(t + h, StateVec(x + h * k3), k4);
  x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  x.segment<4>(3).normalize();
}

/// The same RK4 step on the platform state x and the drum state z together (z may be empty):
/// f(t, x, z, dx, dz). With an empty z it does x's arithmetic exactly as rk4_step above.
template <class F>
void rk4_step(StateVec& x, DriveStateVec& z, double t, double h, F&& f) {
  StateVec k1, k2, k3, k4;
  DriveStateVec l1, l2, l3, l4;
  f(t, x, z, k1, l1);
  f(t + 0.5 * h, StateVec(x + 0.5 * h * k1), DriveStateVec(z + 0.5 * h * l1), k2, l2);
  f(t + 0.5 * h, StateVec(x + 0.5 * h * k2), DriveStateVec(z + 0.5 * h * l2), k3, l3);
  f(t + h, StateVec(x + h * k3), DriveStateVec(z + h * l3), k4, l4);
  x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  x.segment<4>(3).normalize();
  if (z.size() > 0) z += (h / 6.0) * (l1 + 2.0 * l2 + 2.0 * l3 + l4);
}

}  // namespace cdpr
