#include "cdpr/dynamics/dynamics.hpp"

#include <Eigen/Cholesky>

#include "cdpr/dynamics/rigid_body.hpp"

namespace cdpr {

bool parse_cable_model(const std::string& name, CableOptions& out) {
  if (name == "massless") {
    out = {false, false};
  } else if (name == "inertial") {
    out = {true, false};
  } else if (name == "inertial_with_weight") {
    out = {true, true};
  } else if (name == "weight_only") {
    out = {false, true};
  } else {
    return false;
  }
  return true;
}

std::string to_string(const CableOptions& c) {
  if (c.inertia && c.weight) return "inertial_with_weight";
  if (c.inertia) return "inertial";
  if (c.weight) return "weight_only";
  return "massless";
}

DynamicsData::DynamicsData(const RobotModel& robot) : kin(robot) {
  M.setZero();
  H.setZero();
  G.setZero();
  Ldot.setZero(robot.num_cables());
}

namespace {
// The rigid platform in the world frame at orientation R (rigid_body.hpp).
RigidBodyInWorld<double> platform_in_world(const RobotModel& robot, const Mat3& R) {
  return rigid_body_in_world(robot.mass_kg(), robot.com_platform_m(), robot.inertia_kg_m2(), R);
}
}  // namespace

Mat6 platform_mass_matrix(const RobotModel& robot, const Mat3& R) {
  return rigid_body_mass_matrix(platform_in_world(robot, R));
}

// Cable inertia: a consistent form of paper eq. 6 (docs/MODEL.md §Cable inertia, §Errata).
//
// Model: cable i is a straight, inextensible line from A_i (a fixed eyelet that can push
// sideways but exerts no moment) to B_i, of uniform density rho, length L, unit vector s.
// Its material is fixed relative to B (it is paid out or reeled in at A), so the point at
// distance r from A moves with
//     v(r) = Ldot s + r sdot,     a(r) = Lddot s + 2 Ldot sdot + r sddot.
// Forces on the material between A and B: the winch tension at A, F_A . s = -t; an eyelet
// reaction at A normal to s; -F_B at B (F_B is what the cable exerts on the platform);
// weight rho L g.
//   Moments about A:  -L s x F_B + (rho L^2 / 2) s x g = int rho r s x a(r) dr
//                      = rho L^2 Ldot s x sdot + (rho L^3 / 3) s x sddot.
//   Forces along s:    F_B . s = -t + rho L g.s - int rho s.a dr
//                      = -t + rho L g.s - rho (L Lddot - L^2 |sdot|^2 / 2).
// With the tip kinematics a_B = Lddot s + 2 Ldot sdot + L sddot and L sdot = v_perp (the
// part of v_B normal to s), this gives, with P = I - s s^T,
//   F_B = -t s - M_c a_B - (rho / 2) |v_perp|^2 s - (rho / 3) Ldot v_perp + rho L (s s^T + P/2) g
//   M_c = rho L (s s^T + P / 3).
// The cable moves with the tip along s (its full mass) and like a rod pinned at A across s (a
// third of it: the tip mass of a rod of inertia m L^2 / 3). For a fixed length (Ldot = 0) the
// transverse part is the tip reaction of a rod rotating about A_i (the check of docs/MODEL.md
// §Cable inertia, tested in test_plant.cpp).
// The paper's -(rho/2) Ldot^2 s term is a momentum flux through A: with t taken as the tension
// just inside the free span, it belongs to the winch side and does not act on the platform.
// The platform feels [F_B; E x F_B] = Gamma^T F_B with Gamma = [I, -[E]x] (a_B = Gamma xddot +
// w x (w x E)), so each cable adds Gamma^T M_c Gamma to M and the rest to H and G.
void compute_dynamics(const RobotModel& robot, const CableOptions& cables, const Pose& pose,
                      const Vec6& twist, DynamicsData& d) {
  inverse_kinematics(robot, pose, d.kin);
  compute_dynamics_given_kinematics(robot, cables, pose, twist, d);
}

void compute_dynamics_given_kinematics(const RobotModel& robot, const CableOptions& cables,
                                       const Pose& pose, const Vec6& twist, DynamicsData& d) {
  const Vec3 v = twist.head<3>();
  const Vec3 w = twist.tail<3>();
  const Vec3& g = robot.gravity_m_s2();

  const RigidBodyInWorld<double> body = platform_in_world(robot, pose.R_world_platform);
  d.M = rigid_body_mass_matrix(body);
  d.H = rigid_body_bias(body, w);
  d.G = rigid_body_gravity(body, g);
  d.Ldot.noalias() = d.kin.J * twist;

  const double rho = robot.cable_density_kg_per_m();
  if (!(cables.inertia || cables.weight) || rho == 0.0) return;
  const int n = robot.num_cables();
  // With Mc = (rho L / 3)(I + 2 s s^T) and Gamma^T s = j (row i of J, transposed):
  //   Gamma^T Mc Gamma = w (Gamma^T Gamma + 2 j j^T),  w = rho L / 3,
  //   Gamma^T Gamma = [I, -[E]x; [E]x, |E|^2 I - E E^T],
  // so the sums over cables need only a few scalars and 3-vectors plus sum 2 w j j^T.
  double sw = 0.0;
  Vec3 swE = Vec3::Zero();
  Mat3 swEE = Mat3::Zero();
  for (int i = 0; i < n; ++i) {
    const Vec3 s = d.kin.s.col(i);
    const Vec3 E = d.kin.E.col(i);
    const double L = d.kin.L[i];
    if (cables.inertia) {
      const double wi = rho * L / 3.0;
      sw += wi;
      swE += wi * E;
      swEE += wi * (E.squaredNorm() * Mat3::Identity() - E * E.transpose());
      // 2 w j j^T, with j = row i of J; a fixed-size rank-1 update (a dynamic-size
      // J^T diag J product would go through Eigen's GEMM path).
      const Vec6 j = d.kin.J.row(i).transpose();
      d.M.noalias() += (2.0 * wi) * j * j.transpose();
      const Vec3 vB = v + w.cross(E);
      const double Ld = d.Ldot[i];
      const Vec3 vperp = vB - Ld * s;
      const Vec3 u = w.cross(w.cross(E));  // a_B = Gamma xddot + u
      // The cable pushes -fv on the platform, so +Gamma^T fv joins H on the left-hand side.
      const Vec3 fv = wi * (u + 2.0 * s.dot(u) * s) + 0.5 * rho * vperp.squaredNorm() * s +
                      (rho / 3.0) * Ld * vperp;
      d.H.head<3>() += fv;
      d.H.tail<3>() += E.cross(fv);
    }
    if (cables.weight) {
      // All of the axial weight and half of the transverse weight reach the platform.
      const Vec3 fw = rho * L * (g.dot(s) * s + 0.5 * (g - g.dot(s) * s));
      d.G.head<3>() -= fw;
      d.G.tail<3>() -= E.cross(fw);
    }
  }
  if (cables.inertia) {
    const Mat3 Sx = skew(swE);
    d.M.topLeftCorner<3, 3>().diagonal().array() += sw;
    d.M.topRightCorner<3, 3>() -= Sx;
    d.M.bottomLeftCorner<3, 3>() += Sx;
    d.M.bottomRightCorner<3, 3>() += swEE;
  }
}

Vec6 forward_dynamics(const DynamicsData& d, const VecM& tensions_N, const Vec6& w_d) {
  const Vec6 rhs = -(d.kin.J.transpose() * tensions_N) + w_d - d.H - d.G;
  return d.M.llt().solve(rhs);
}

Vec6 inverse_dynamics(const DynamicsData& d, const Vec6& xddot) { return d.M * xddot + d.H + d.G; }

Vec3 cable_force_on_platform(const CableOptions& cables, double rho, double L, const Vec3& s,
                             const Vec3& vB, const Vec3& aB, const Vec3& g, double tension_N) {
  Vec3 f = -tension_N * s;
  const Mat3 ss = s * s.transpose();
  const Mat3 P = Mat3::Identity() - ss;
  if (cables.inertia) {
    const double Ld = s.dot(vB);
    const Vec3 vperp = vB - Ld * s;
    f -= rho * L * (ss + P / 3.0) * aB + 0.5 * rho * vperp.squaredNorm() * s +
         (rho / 3.0) * Ld * vperp;
  }
  if (cables.weight) f += rho * L * (ss + 0.5 * P) * g;
  return f;
}

double kinetic_energy(const RobotModel& robot, const CableOptions& cables, const Pose& pose,
                      const Vec6& twist, const KinematicsData& kin) {
  const Mat6 M = platform_mass_matrix(robot, pose.R_world_platform);
  double T = 0.5 * twist.dot(M * twist);
  if (cables.inertia) {
    // T_cable = int 1/2 rho |Ldot s + r sdot|^2 dr = 1/2 rho L (Ldot^2 + |v_perp|^2 / 3).
    const double rho = robot.cable_density_kg_per_m();
    const Vec3 v = twist.head<3>(), w = twist.tail<3>();
    for (int i = 0; i < robot.num_cables(); ++i) {
      const Vec3 vB = v + w.cross(kin.E.col(i));
      const double Ld = kin.s.col(i).dot(vB);
      const Vec3 vperp = vB - Ld * kin.s.col(i);
      T += 0.5 * rho * kin.L[i] * (Ld * Ld + vperp.squaredNorm() / 3.0);
    }
  }
  return T;
}

}  // namespace cdpr
