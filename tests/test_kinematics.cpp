// Kinematics identities: the analytic Jacobian (paper eq. 5) against central finite
// differences of the inverse kinematics (paper eq. 2).
#include <gtest/gtest.h>

#include <random>

#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/so3.hpp"
#include "test_util.hpp"

namespace cdpr {
namespace {

// log_so3 inverts exp_so3 (Rodrigues' formula, an independent route) for angles from 1e-9 rad
// to just below pi, including both sides of log's small-angle series (|v| / w = 1e-2, an angle
// of about 0.02 rad), to rounding: 4e-16 relative, plus near pi what the rounding of R
// allows (the axis is ill-determined there).
TEST(So3, LogInvertsExpFromTinyAnglesToNearPi) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  const double angles[] = {1e-9,   1e-6, 1e-4, 0.0199, 0.019999, 0.02, 0.020001,
                           0.0201, 0.1,  1.0,  2.0,    3.0,      3.14, 3.1415};
  for (const double a : angles)
    for (int k = 0; k < 200; ++k) {
      const Vec3 axis = Vec3(g(rng), g(rng), g(rng)).normalized();
      const Vec3 phi = a * axis;
      const Vec3 back = log_so3(exp_so3(phi));
      // Near pi, R's rounding (1e-16) moves the axis by ~1e-16 / (pi - a).
      const double tol = a < 1.0 ? 4e-16 * a : 4e-16 * a + 1e-16 / (M_PI - a);
      EXPECT_LE((back - phi).norm(), tol) << "angle " << a << " trial " << k;
    }
  EXPECT_EQ(log_so3(Mat3::Identity()), Vec3::Zero());
}

TEST(Kinematics, JacobianMatchesCentralFiniteDifferences) {
  const RobotModel robot(default_robot_params());
  std::mt19937_64 rng(20261213);
  KinematicsData kd(robot), kp(robot), km(robot);
  const double h = 1e-6;
  double worst = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Pose x = test::random_pose(rng);
    inverse_kinematics(robot, x, kd);
    for (int k = 0; k < 6; ++k) {
      inverse_kinematics(robot, test::twist_step(x, k, h), kp);
      inverse_kinematics(robot, test::twist_step(x, k, -h), km);
      const VecM fd = (kp.L - km.L) / (2.0 * h);
      const VecM an = kd.J.col(k);
      const double rel = (fd - an).norm() / std::max(an.norm(), 1e-3);
      worst = std::max(worst, rel);
    }
  }
  EXPECT_LT(worst, 1e-7);
}

TEST(Kinematics, LengthsMatchDefinition) {
  const RobotModel robot(default_robot_params());
  KinematicsData kd(robot);
  inverse_kinematics(robot, Pose{}, kd);
  // At home, every cable joins (±1, ±2, ±0.5) to (±0.1, ±0.1, ±0.1) of the same signs.
  const double expected = Vec3(0.9, 1.9, 0.4).norm();
  for (int i = 0; i < robot.num_cables(); ++i) EXPECT_NEAR(kd.L[i], expected, 1e-15);
  // W t = -J^T t: equal tensions at home give zero net wrench by symmetry.
  const VecM t = VecM::Constant(robot.num_cables(), 50.0);
  EXPECT_LT((structure_matrix(kd) * t).norm(), 1e-12);
}

}  // namespace
}  // namespace cdpr
