// Pulley kinematics (docs/MODEL.md §Pulleys): the wrapped length against hand-computed planar
// cases, the geometric identities of the tangent construction, the Jacobian against central
// finite differences, the radius-0 limit against the plain model, forward kinematics with
// pulleys, and the robot file's "pulley" field.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "cdpr/io/robot_json.hpp"
#include "cdpr/kinematics/forward_kinematics.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/kinematics/pulley.hpp"
#include "cdpr/model/so3.hpp"
#include "test_util.hpp"

namespace cdpr {
namespace {

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Vec3(g(rng), g(rng), g(rng)).normalized();
}

// The default robot with a pulley of radius r on every cable; axes vertical (the incoming
// cable runs up to the top anchors and down to the bottom ones), or random if rng is given.
RobotParams pulley_params(double r, std::mt19937_64* rng = nullptr) {
  RobotParams p = default_robot_params();
  p.pulleys.resize(p.frame_anchors_m.size());
  for (std::size_t i = 0; i < p.pulleys.size(); ++i) {
    PulleyParams q;
    q.radius_m = r;
    q.axis = rng ? random_unit(*rng) : Vec3(0.0, 0.0, p.frame_anchors_m[i].z() > 0 ? 1.0 : -1.0);
    p.pulleys[i] = q;
  }
  return p;
}

// B directly below the centre at distance 1 of a pulley of radius 0.1 (axis +z, anchor at the
// origin, plane x-z): the cable goes up, over the top, and leaves just below the far side,
// where the tangent from B touches: beta = pi + asin(r / d), free length sqrt(d^2 - r^2).
TEST(Pulley, PlanarCaseBelowTheCentre) {
  const double r = 0.1;
  const Vec3 B(r, 0.0, -1.0);
  const PulleyGeometry<double> g = pulley_geometry<double>(B, Vec3::Zero(), Vec3::UnitZ(), r);
  const double beta = M_PI + std::asin(0.1), f = std::sqrt(0.99);
  EXPECT_NEAR(g.wrap_angle, beta, 1e-15);
  EXPECT_NEAR(g.free_length, f, 1e-15);
  EXPECT_NEAR(g.length, r * beta + f, 1e-15);
  // C = M + r (cos theta, 0, sin theta), theta = -asin(0.1) = beta3 - pi / 2.
  EXPECT_LE((g.exit - Vec3(r + r * std::sqrt(0.99), 0.0, -0.01)).norm(), 1e-16);
  // u from C to B: (B - C) / f = (-0.1 sqrt(.99), 0, -0.99) / sqrt(.99) = (-0.1, 0, -sqrt(.99)).
  EXPECT_LE((g.u - Vec3(-0.1, 0.0, -std::sqrt(0.99))).norm(), 2e-16);
}

// B level with the pulley's top, 1 m beyond it: the cable leaves at the top after a quarter
// turn, horizontally. Turning B about the swivel axis turns the pulley with it and leaves the
// length unchanged.
TEST(Pulley, PlanarCaseQuarterTurnAndSwivel) {
  const double r = 0.1;
  const Vec3 a(0.3, -0.2, 1.0);
  for (const double gamma : {0.0, 0.7, 2.0, -2.5}) {
    const Vec3 xp(std::cos(gamma), std::sin(gamma), 0.0);
    const Vec3 B = a + 1.1 * xp + Vec3(0.0, 0.0, r);
    const PulleyGeometry<double> g = pulley_geometry<double>(B, a, Vec3::UnitZ(), r);
    EXPECT_NEAR(g.wrap_angle, M_PI / 2.0, 1e-15) << gamma;
    EXPECT_NEAR(g.free_length, 1.0, 1e-15) << gamma;
    EXPECT_NEAR(g.length, r * M_PI / 2.0 + 1.0, 1e-15) << gamma;
    EXPECT_LE((g.exit - (a + r * xp + Vec3(0.0, 0.0, r))).norm(), 1e-15) << gamma;
    EXPECT_LE((g.u - xp).norm(), 1e-15) << gamma;
  }
}

// At random poses and axes: C is on the pulley circle (|C - M| = r, in the plane of the axis and
// B), the free segment is tangent there ((C - M) . u = 0), and the length is the arc plus the
// free segment. Coordinates reach 5 m: a few ulp there (8.9e-16 each) is 1e-14.
TEST(Pulley, TangentConstructionIdentities) {
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 a(u(rng), u(rng), u(rng)), z = random_unit(rng);
    const double r = 0.2 * std::abs(u(rng));
    const Vec3 B = a + 3.0 * Vec3(u(rng), u(rng), u(rng));
    const Vec3 d = B - a, horiz = d - z.dot(d) * z;
    if (horiz.norm() < 1e-3 || std::hypot(horiz.norm() - r, z.dot(d)) < r + 1e-3) continue;
    const Vec3 M = a + r * horiz.normalized();
    const PulleyGeometry<double> g = pulley_geometry<double>(B, a, z, r);
    EXPECT_NEAR((g.exit - M).norm(), r, 1e-14) << k;
    EXPECT_NEAR((g.exit - M).dot(g.u), 0.0, 1e-14) << k;
    EXPECT_NEAR((g.exit - a).dot(z.cross(horiz.normalized())), 0.0, 1e-14) << k;
    EXPECT_NEAR(g.u.norm(), 1.0, 1e-15) << k;
    EXPECT_NEAR(g.length, r * g.wrap_angle + (B - g.exit).norm(), 1e-14) << k;
    EXPECT_GE(g.wrap_angle, 0.0);
    EXPECT_LT(g.wrap_angle, 2.0 * M_PI);
  }
}

// Radius 0 is the paper's eyelet: every output of inverse_kinematics is the same to the bit.
TEST(Pulley, RadiusZeroIsThePlainModelExactly) {
  std::mt19937_64 rng(20261214);
  const RobotModel plain(default_robot_params());
  const RobotModel zero(pulley_params(0.0, &rng));
  ASSERT_TRUE(zero.has_pulleys());
  KinematicsData a(plain), b(zero);
  for (int trial = 0; trial < 500; ++trial) {
    const Pose x = test::random_pose(rng);
    inverse_kinematics(plain, x, a);
    inverse_kinematics(zero, x, b);
    EXPECT_TRUE(a.L == b.L) << trial;
    EXPECT_TRUE(a.J == b.J) << trial;
    EXPECT_TRUE(a.s == b.s) << trial;
    EXPECT_TRUE(a.l == b.l) << trial;
    EXPECT_TRUE(a.E == b.E) << trial;
    EXPECT_TRUE(b.exit == plain.frame_anchors()) << trial;
  }
}

// The reference construction (pulley_geometry) at r = 0 is the straight cable to the bit, and
// the inverse kinematics, which rearranges it for speed, agrees with it to rounding.
TEST(Pulley, ReferenceAtRadiusZeroAndFastPathAgree) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 p(u(rng), u(rng), u(rng)), a(2 * u(rng), 2 * u(rng), 2 * u(rng));
    const Vec3 b(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng));
    const Mat3 R = exp_so3(Vec3(u(rng), u(rng), u(rng)));
    const CableGeometry<double> c = cable_geometry<double>(p, R, a, b);
    const PulleyGeometry<double> g =
        pulley_geometry<double>(Vec3(p + c.E), a, random_unit(rng), 0.0);
    EXPECT_EQ(g.length, c.L);
    EXPECT_TRUE(g.free == c.l);
    EXPECT_TRUE(g.exit == a);
  }
  const RobotModel robot(pulley_params(0.12, &rng));
  KinematicsData kd(robot);
  for (int trial = 0; trial < 200; ++trial) {
    const Pose x = test::random_pose(rng);
    inverse_kinematics(robot, x, kd);
    for (int i = 0; i < 8; ++i) {
      const PulleyGeometry<double> g =
          pulley_geometry<double>(Vec3(x.p_world + kd.E.col(i)), robot.frame_anchors().col(i),
                                  robot.pulley_axes().col(i), robot.pulley_radii()[i]);
      EXPECT_NEAR(kd.L[i], g.length, 4e-15);
      EXPECT_LE((kd.exit.col(i) - g.exit).norm(), 4e-15);
      EXPECT_LE((kd.s.col(i) - g.u).norm(), 4e-15);
      EXPECT_LE((kd.l.col(i) - g.free).norm(), 4e-15);
    }
  }
}

// The inverse kinematics' atan2 against std::atan2 in every octant, at the axes and with
// unequal scales: within 4.5e-16 (the result's rounding near pi plus a few ulp).
TEST(Pulley, FastAtan2MatchesStd) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ang(-M_PI, M_PI);
  std::normal_distribution<double> g(0.0, 3.0);
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double th = ang(rng), scale = std::exp(g(rng));
    const double x = scale * std::cos(th), y = scale * std::sin(th) * (k % 3 ? 1.0 : 1e-3);
    worst = std::max(worst, std::abs(detail::atan2_fast(y, x) - std::atan2(y, x)));
  }
  EXPECT_LE(worst, 4.5e-16);
  for (const double x : {-2.0, -0.0, 0.0, 3.0})
    for (const double y : {-1.5, 0.0, 0.5})
      if (x != 0.0 || y != 0.0) {
        EXPECT_NEAR(detail::atan2_fast(y, x), std::atan2(y, x), 4.5e-16) << x << " " << y;
      }
  EXPECT_EQ(detail::atan2_fast(1.0, 1.0), M_PI / 4.0);
}

// Ldot = J xdot: the Jacobian rows [u^T, (E x u)^T] against central differences of the wrapped
// length along each twist direction (a world-frame rotation for the angular part). The FD error
// is the rounding of L (a few ulp of 3 m, 4e-16 each) over 2h, about 1e-9, plus the truncation
// h^2 L''' / 6: L''' ~ 1 / rho^2 across the pulley plane (rho >= 0.2 m below), under 1e-11.
TEST(Pulley, JacobianMatchesCentralFiniteDifferences) {
  std::mt19937_64 rng(20261215);
  const double h = 1e-6;
  double worst = 0.0;
  for (int robot_k = 0; robot_k < 20; ++robot_k) {
    const double r = robot_k % 2 ? 0.05 : 0.15;
    const RobotModel robot(robot_k < 4 ? pulley_params(r) : pulley_params(r, &rng));
    KinematicsData kd(robot), kp(robot), km(robot);
    for (int trial = 0; trial < 50; ++trial) {
      const Pose x = test::random_pose(rng);
      inverse_kinematics(robot, x, kd);
      for (int k = 0; k < 6; ++k) {
        inverse_kinematics(robot, test::twist_step(x, k, h), kp);
        inverse_kinematics(robot, test::twist_step(x, k, -h), km);
        const VecM fd = (kp.L - km.L) / (2.0 * h);
        for (int i = 0; i < robot.num_cables(); ++i) {
          // The length has a cone point where B crosses the swivel axis; stay clear of it.
          const Vec3 B = x.p_world + kd.E.col(i), d = B - robot.frame_anchors().col(i);
          const Vec3 z = robot.pulley_axes().col(i);
          if ((d - z.dot(d) * z).norm() < 0.2) continue;
          worst = std::max(worst, std::abs(fd[i] - kd.J(i, k)));
        }
      }
    }
  }
  EXPECT_LT(worst, 3e-9);
}

// The wrapped path is longer than the straight one (a straight line is the shortest path from
// a to B) and by less than the arc plus |C - a| (triangle inequality): the finite-difference
// test above is not passing on the plain model's numbers.
TEST(Pulley, PulleysLengthenTheCablesWithinTheTriangleBound) {
  std::mt19937_64 rng(3);
  const RobotModel plain(default_robot_params()), with(pulley_params(0.1));
  KinematicsData kp(plain), kw(with);
  for (int trial = 0; trial < 100; ++trial) {
    const Pose x = test::random_pose(rng);
    inverse_kinematics(plain, x, kp);
    inverse_kinematics(with, x, kw);
    for (int i = 0; i < 8; ++i) {
      const double arc = kw.L[i] - kw.l.col(i).norm();
      EXPECT_GT(kw.L[i] - kp.L[i], 1e-3) << trial << " " << i;
      EXPECT_LE(kw.L[i] - kp.L[i], arc + (kw.exit.col(i) - with.frame_anchors().col(i)).norm());
      EXPECT_GT(arc, 0.1 * M_PI / 2.0);  // at least a quarter turn: B is below the top anchors
    }
  }
}

// Forward kinematics (both solvers) inverts the pulley inverse kinematics.
TEST(Pulley, ForwardKinematicsRecoversThePose) {
  std::mt19937_64 rng(7);
  const RobotModel robot(pulley_params(0.08));
  for (int trial = 0; trial < 20; ++trial) {
    const Pose truth = test::random_pose(rng);
    const VecM L = cable_lengths(robot, truth);
    for (const bool lm : {false, true}) {
      const FkResult r =
          lm ? forward_kinematics_lm(robot, L, Pose{}) : forward_kinematics(robot, L, Pose{});
      ASSERT_EQ(r.status, FkStatus::Converged) << trial << " lm " << lm;
      EXPECT_LE((r.pose.p_world - truth.p_world).norm(), 1e-7) << trial;
      EXPECT_LE((r.pose.R_world_platform - truth.R_world_platform).norm(), 1e-6) << trial;
    }
  }
}

nlohmann::json doc_with_pulley(const nlohmann::json& pulley) {
  nlohmann::json j = robot_to_json(RobotModel(default_robot_params()));
  j["cables"][2]["pulley"] = pulley;
  return j;
}

void expect_error(const nlohmann::json& j, const std::string& parts_joined) {
  try {
    robot_from_json(j, "doc.json");
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    std::size_t from = 0;
    while (from < parts_joined.size()) {
      const std::size_t bar = parts_joined.find('|', from);
      const std::string part = parts_joined.substr(from, bar - from);
      EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' not in: " << what;
      from = bar == std::string::npos ? parts_joined.size() : bar + 1;
    }
  }
}

TEST(PulleyJson, ReadsWritesAndRoundTrips) {
  const RobotModel r =
      robot_from_json(doc_with_pulley({{"radius_m", 0.05}, {"axis", {0, 0, 2}}}), "doc.json");
  ASSERT_TRUE(r.has_pulleys());
  EXPECT_TRUE(r.has_pulley(2));
  EXPECT_FALSE(r.has_pulley(1));
  EXPECT_EQ(r.pulley_radii()[2], 0.05);
  EXPECT_EQ(r.pulley_axes().col(2), Vec3::UnitZ());
  const RobotModel back = robot_from_json(robot_to_json(r), "round trip");
  EXPECT_TRUE(back.has_pulley(2));
  EXPECT_FALSE(back.has_pulley(0));
  EXPECT_EQ(back.pulley_radii(), r.pulley_radii());
  EXPECT_EQ(back.pulley_axes(), r.pulley_axes());
  // Without any pulley the document has no "pulley" key (files stay as they were).
  EXPECT_FALSE(robot_to_json(RobotModel(default_robot_params()))["cables"][0].contains("pulley"));
  // The axis defaults to +z.
  const RobotModel d = robot_from_json(doc_with_pulley({{"radius_m", 0.05}}), "doc.json");
  EXPECT_EQ(d.pulley_axes().col(2), Vec3::UnitZ());
}

TEST(PulleyJson, RejectsBadPulleys) {
  expect_error(doc_with_pulley({{"radius_m", -0.01}}),
               "doc.json|cables[2].pulley.radius_m|expected a radius >= 0|got -0.01");
  expect_error(doc_with_pulley({{"radius_m", 0.05}, {"axis", {0, 0, 0}}}),
               "doc.json|cables[2].pulley.axis|expected a non-zero direction|got [0,0,0]");
  expect_error(doc_with_pulley({{"radius_m", 0.05}, {"axis", {0, 0}}}),
               "doc.json|cables[2].pulley.axis");
  expect_error(doc_with_pulley({{"radius_m", "big"}}), "doc.json|cables[2].pulley.radius_m");
  expect_error(doc_with_pulley({{"radius", 0.05}}), "doc.json|cables[2].pulley|radius");
  expect_error(doc_with_pulley(0.05), "doc.json|cables[2].pulley|expected an object");
  // A pulley so large that the platform anchor is inside it at home has no tangent.
  expect_error(doc_with_pulley({{"radius_m", 5.0}}),
               "doc.json|cables[2].pulley.radius_m|within the pulley");
}

}  // namespace
}  // namespace cdpr
