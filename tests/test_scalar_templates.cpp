// The scalar-templated models (cable length, rigid-body Newton-Euler terms) evaluated with
// ceres::Jet: the value must be the double one, and the automatic derivative must be the
// analytic one (the Jacobian row of paper eq. 5, the mass matrix).
#include <ceres/jet.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

#include <random>

#include "cdpr/dynamics/rigid_body.hpp"
#include "cdpr/kinematics/cable_length.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "test_util.hpp"

namespace cdpr {
namespace {

using Jet6 = ceres::Jet<double, 6>;
using V3J = Eigen::Matrix<Jet6, 3, 1>;
using M3J = Eigen::Matrix<Jet6, 3, 3>;

V3J constant(const Vec3& v) { return v.cast<Jet6>(); }

// p + dp and exp(phi) R as Jets at dp = phi = 0, derivative slots 0-2 for dp and 3-5 for phi:
// the twist coordinates of paper eq. 5 (a world-frame rotation increment). The rotation goes
// through ceres::AngleAxisToRotationMatrix, the angle-axis parameterisation of ceres/rotation.h.
void jet_pose(const Pose& x, V3J& p, M3J& R) {
  Jet6 phi[3];
  for (int k = 0; k < 3; ++k) {
    p[k] = Jet6(x.p_world[k], k);
    phi[k] = Jet6(0.0, 3 + k);
  }
  M3J dR;  // column-major, as ceres::ColumnMajorAdapter3x3 expects of a plain pointer
  ceres::AngleAxisToRotationMatrix(phi, dR.data());
  R = dR * x.R_world_platform.cast<Jet6>();
}

TEST(CableLengthJet, ValueAndDerivativeMatchInverseKinematics) {
  const RobotModel robot(default_robot_params());
  std::mt19937_64 rng(20261214);
  KinematicsData kd(robot);
  double worst_value = 0.0, worst_row = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Pose x = test::random_pose(rng);
    inverse_kinematics(robot, x, kd);
    V3J p;
    M3J R;
    jet_pose(x, p, R);
    for (int i = 0; i < robot.num_cables(); ++i) {
      const Vec3 a = robot.frame_anchors().col(i), b = robot.platform_anchors().col(i);
      const Jet6 L = cable_length(p, R, constant(a), constant(b));
      // Independent double evaluation of paper eqs. 1-2.
      const double L_def = (x.p_world + x.R_world_platform * b - a).norm();
      worst_value = std::max({worst_value, std::abs(L.a - L_def), std::abs(L.a - kd.L[i])});
      // Analytic row [s^T, (E x s)^T] with s = l / L, E = R b.
      const Vec3 s = (x.p_world + x.R_world_platform * b - a) / L_def;
      const Vec3 E = x.R_world_platform * b;
      Vec6 row;
      row << s, E.cross(s);
      worst_row = std::max(worst_row, (L.v - row).cwiseAbs().maxCoeff());
      worst_row = std::max(worst_row, (L.v - kd.J.row(i).transpose()).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst_value, 1e-14);
  EXPECT_LT(worst_row, 1e-14);
}

TEST(CableLengthJet, AnchorDerivativesAndQuaternionRotation) {
  // dL/da = -s and dL/db = R^T s; the same length with an Eigen quaternion as the rotation
  // (the parameterisation of ceres::EigenQuaternionManifold).
  const RobotModel robot(default_robot_params());
  std::mt19937_64 rng(7);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Pose x = test::random_pose(rng);
    const int i = trial % robot.num_cables();
    const Vec3 a = robot.frame_anchors().col(i), b = robot.platform_anchors().col(i);
    V3J aj, bj;
    for (int k = 0; k < 3; ++k) {
      aj[k] = Jet6(a[k], k);
      bj[k] = Jet6(b[k], 3 + k);
    }
    const Eigen::Quaternion<Jet6> q = Quat(x.R_world_platform).cast<Jet6>();
    const Jet6 Lq = cable_length(constant(x.p_world), q, aj, bj);
    const Jet6 LR = cable_length(constant(x.p_world), x.R_world_platform.cast<Jet6>(), aj, bj);
    const Vec3 l = x.p_world + x.R_world_platform * b - a;
    const Vec3 s = l.normalized();
    Vec6 expected;
    expected << -s, x.R_world_platform.transpose() * s;
    worst = std::max({worst, std::abs(Lq.a - l.norm()), std::abs(LR.a - l.norm()),
                      (Lq.v - expected).cwiseAbs().maxCoeff(),
                      (LR.v - expected).cwiseAbs().maxCoeff()});
  }
  EXPECT_LT(worst, 1e-14);
}

TEST(RigidBodyJet, WrenchIsNewtonEulerAndItsDerivativeTheMassMatrix) {
  // Against the Newton-Euler equations about G written out directly (independent of the
  // M, H, G split): f = m (a + w_dot x c + w x (w x c) - g), n = I_c w_dot + w x I_c w + c x f.
  // With Jets on xddot, d wrench / d xddot = M, which must be symmetric.
  const double m = 5.3;
  const Vec3 com_B(0.01, -0.02, 0.015);
  Mat3 I_B;
  I_B << 0.04, 0.002, -0.001, 0.002, 0.03, 0.003, -0.001, 0.003, 0.05;
  const Vec3 g(0.0, 0.0, -9.81);
  std::mt19937_64 rng(11);
  double worst_value = 0.0, worst_M = 0.0, worst_sym = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Pose x = test::random_pose(rng, 1.0);
    const Vec3 w = test::random_vec6(rng, 0.5).tail<3>();
    const Vec6 xddot = test::random_vec6(rng, 2.0);
    const Mat3& R = x.R_world_platform;
    const Vec3 c = R * com_B;
    const Mat3 Ic = R * I_B * R.transpose();
    const Vec3 a = xddot.head<3>(), alpha = xddot.tail<3>();
    Vec6 direct;
    direct.head<3>() = m * (a + alpha.cross(c) + w.cross(w.cross(c)) - g);
    direct.tail<3>() = Ic * alpha + w.cross(Ic * w) + c.cross(direct.head<3>());

    const auto body = rigid_body_in_world<double>(m, com_B, I_B, R);
    const Vec6 f = rigid_body_wrench(body, w, xddot, g);
    worst_value = std::max(worst_value, (f - direct).cwiseAbs().maxCoeff());

    const auto body_j =
        rigid_body_in_world<Jet6>(Jet6(m), com_B.cast<Jet6>(), I_B.cast<Jet6>(), R.cast<Jet6>());
    Eigen::Matrix<Jet6, 6, 1> xddot_j;
    for (int k = 0; k < 6; ++k) xddot_j[k] = Jet6(xddot[k], k);
    const Eigen::Matrix<Jet6, 6, 1> f_j =
        rigid_body_wrench(body_j, constant(w), xddot_j, constant(g));
    const Mat6 M = rigid_body_mass_matrix(body);
    worst_sym = std::max(worst_sym, (M - M.transpose()).cwiseAbs().maxCoeff());
    for (int r = 0; r < 6; ++r) {
      worst_value = std::max(worst_value, std::abs(f_j[r].a - direct[r]));
      worst_M = std::max(worst_M, (f_j[r].v.transpose() - M.row(r)).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst_value, 1e-12);
  EXPECT_LT(worst_M, 1e-14);
  EXPECT_LT(worst_sym, 1e-15);
}

}  // namespace
}  // namespace cdpr
