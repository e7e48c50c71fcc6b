// Platform and cable dynamics: M(x) xddot + H(x, xdot) + G(x) = W t + w_d.
//
// xdot = [v_G; w] and xddot = [a_G; w_dot], all in the world frame, G the platform origin.
// The cable terms (inertia, weight) are what the controllers' model does not know: they are
// added to M, H and G here, in the plant only.
#pragma once

#include <string>

#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/types.hpp"
#include "cdpr/registry/registry.hpp"

namespace cdpr {

/// Which physics the cables carry.
struct CableOptions {
  bool inertia = false;  ///< inertial reaction of a straight cable of mass rho L (see dynamics.cpp)
  bool weight = false;   ///< the cables' own weight (the paper neglects it)
  /// Axial elasticity (docs/MODEL.md §Elastic cables and winches): the tension follows from the
  /// stretch of the unstretched length the winch pays out, and the encoders measure that length.
  /// The platform terms above are unchanged; the simulator computes the tension.
  bool elastic = false;
  /// Sag (docs/MODEL.md §Elastic catenary): each elastic cable hangs as Irvine's catenary under
  /// its own weight, and the platform feels the catenary's end force instead of -t s.
  bool sag = false;
};

/// Cable-model registry entry: a named combination of the cable physics the plant implements
/// (core/src/dynamics/cable_models/, one file each). A new combination is one new file; a new
/// kind of physics (elasticity, sag) is a new term here and in compute_dynamics.
struct CableModelEntry : EntryInfo {
  CableOptions physics;
};
using CableModelRegistry = Registry<CableModelEntry>;
/// Built-ins: massless, inertial, inertial_with_weight, weight_only.
CableModelRegistry& cable_model_registry();

/// The physics of a registered cable model; false (and `out` unchanged) if unknown.
bool parse_cable_model(const std::string& name, CableOptions& out);
/// The registered name of a physics combination ("custom" if none has it).
std::string to_string(const CableOptions& c);

/// Dynamic terms at one state. Scratch sized from the model; reuse it.
struct DynamicsData {
  explicit DynamicsData(const RobotModel& robot);
  KinematicsData kin;
  Mat6 M;     ///< 6 x 6 mass matrix (platform + cable inertia), symmetric positive definite
  Vec6 H;     ///< Coriolis, centrifugal and gyroscopic terms
  Vec6 G;     ///< gravity (platform and, if enabled, cable weight)
  VecM Ldot;  ///< m, cable length rates J xdot (m/s)
};

/// Fills kin (inverse kinematics), M, H, G and Ldot of `d` at (pose, twist).
void compute_dynamics(const RobotModel& robot, const CableOptions& cables, const Pose& pose,
                      const Vec6& twist, DynamicsData& d);
/// The same when d.kin already holds inverse_kinematics(robot, pose) (saves one IK per stage).
void compute_dynamics_given_kinematics(const RobotModel& robot, const CableOptions& cables,
                                       const Pose& pose, const Vec6& twist, DynamicsData& d);

/// xddot from the terms in `d` (after compute_dynamics): solves M xddot = W t + w_d - H - G.
Vec6 forward_dynamics(const DynamicsData& d, const VecM& tensions_N, const Vec6& w_d);

/// The wrench the cables plus disturbance must supply for acceleration xddot:
/// W t + w_d = M xddot + H + G.
Vec6 inverse_dynamics(const DynamicsData& d, const Vec6& xddot);

/// The force cable i exerts on the platform at B_i under tension t, from the per-cable model
/// in dynamics.cpp: -t s, plus (with inertia) -M_c a_B - rho/2 |v_perp|^2 s - rho/3 Ldot v_perp,
/// plus (with weight) rho L (s s^T + P/2) g. v_B and a_B are the anchor's world velocity and
/// acceleration. compute_dynamics assembles the same terms into M, H and G.
Vec3 cable_force_on_platform(const CableOptions& cables, double rho_kg_per_m, double L_m,
                             const Vec3& s, const Vec3& vB, const Vec3& aB, const Vec3& g,
                             double tension_N);

/// Kinetic energy of the platform and, with inertial cables, of the cables (J).
double kinetic_energy(const RobotModel& robot, const CableOptions& cables, const Pose& pose,
                      const Vec6& twist, const KinematicsData& kin);

/// Spatial mass matrix of the rigid platform alone about G, in the world frame (6 x 6).
Mat6 platform_mass_matrix(const RobotModel& robot, const Mat3& R_world_platform);
/// platform_mass_matrix(robot, R) * xddot, without forming the matrix.
Vec6 platform_mass_times(const RobotModel& robot, const Mat3& R_world_platform, const Vec6& xddot);

}  // namespace cdpr
