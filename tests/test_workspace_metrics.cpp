// Workspace metrics against hand-computed values (docs/MODEL.md §Workspace metrics): the
// condition number and tension factor of a sign-symmetric robot at its centre in closed form,
// the capacity margin of a box-shaped available set, the capacity margin as the radius of the
// largest ball (checked by the independent tension LP), per-cable tension bounds and length
// limits, and the total-orientation scan against a serial conjunction over the cone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cdpr/io/robot_json.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "cdpr/workspace/workspace.hpp"
#include "cdpr/workspace/workspace_metrics.hpp"
#include "cdpr/workspace/workspace_volume.hpp"
#include "test_util.hpp"

namespace cdpr {
namespace {

Vec6 box(double force_N, double moment_Nm) {
  Vec6 h;
  h << force_N, force_N, force_N, moment_Nm, moment_Nm, moment_Nm;
  return h;
}

// One cable a -> b and its images under the 8 sign flips D = diag(+-1, +-1, +-1) (applied to
// both anchors). At the centre, J^T J = sum over D of [s; b x s][s; b x s]^T with s -> D s and
// b x s -> det(D) D (b x s): every off-diagonal sum has a factor that averages to zero over the
// flips, so J^T J = 8 diag(s_x^2, s_y^2, s_z^2, m_x^2, m_y^2, m_z^2), m = b x s; and
// sum_D [D s; det(D) D m] = 0, so equal tensions are a null vector.
const Vec3 kA(0.9, 1.7, 0.45), kB(0.08, -0.05, 0.03);

RobotParams sign_symmetric_params() {
  RobotParams p = default_robot_params();
  p.frame_anchors_m.clear();
  p.platform_anchors_m.clear();
  for (int f = 0; f < 8; ++f) {
    const Vec3 d((f & 1) ? -1.0 : 1.0, (f & 2) ? -1.0 : 1.0, (f & 4) ? -1.0 : 1.0);
    p.frame_anchors_m.push_back(d.cwiseProduct(kA));
    p.platform_anchors_m.push_back(d.cwiseProduct(kB));
  }
  p.cable_limits.clear();
  p.pulleys.clear();
  return p;
}

Mat6M structure_at(const RobotModel& robot, const Pose& x) {
  KinematicsData kd(robot);
  inverse_kinematics(robot, x, kd);
  return structure_matrix(kd);
}

TEST(WorkspaceMetrics, ConditionNumberOfASignSymmetricRobotInClosedForm) {
  const RobotModel robot(sign_symmetric_params());
  const Mat6M W = structure_at(robot, Pose{});
  const Vec3 s = (kB - kA).normalized(), mo = kB.cross(s);
  for (const double L : {1.0, 0.1, 0.37}) {
    Vec6 lam;
    lam << s.cwiseAbs2(), mo.cwiseAbs2() / (L * L);
    const double expected = std::sqrt(lam.maxCoeff() / lam.minCoeff());
    EXPECT_NEAR(condition_number(W, L), expected, 1e-9 * expected) << "L = " << L;
  }
  EXPECT_EQ(condition_number(W, 0.0), std::numeric_limits<double>::infinity());
  // A rank-deficient W (two equal force rows) has no finite condition number.
  Mat6M D = W;
  D.row(1) = D.row(0);
  EXPECT_EQ(condition_number(D, 1.0), std::numeric_limits<double>::infinity());
}

TEST(WorkspaceMetrics, TensionFactorByHand) {
  // Symmetric centre: equal tensions are a null vector, the best possible ratio 1.
  const RobotModel robot(sign_symmetric_params());
  EXPECT_NEAR(tension_factor(structure_at(robot, Pose{})), 1.0, 1e-9);
  // W = [I, -v], v > 0: the only null direction is t = (v, 1), ratio min / max = 1 / 6.
  Mat6M W(6, 7);
  W.setZero();
  W.leftCols<6>().setIdentity();
  W.col(6) << -1, -2, -3, -4, -5, -6;
  EXPECT_NEAR(tension_factor(W), 1.0 / 6.0, 1e-12);
  // All cables pulling up: no positive null vector.
  W.col(6) << 1, 2, 3, 4, 5, 6;
  EXPECT_EQ(tension_factor(W), 0.0);
}

// W = [I, -I] (m = 12): the available set {t_a - t_b} is a box, whose capacity margin is the
// smallest distance from the required box to a face, axis by axis.
TEST(WorkspaceMetrics, CapacityMarginOfABoxByHand) {
  Mat6M W(6, 12);
  W << Mat6::Identity(), -Mat6::Identity();
  TensionBounds b = TensionBounds::uniform(12, 0.0, 1.0);
  WrenchSet req;
  req.nominal << 0.3, 0, 0, 0, -0.2, 0;
  req.half_range << 0.1, 0, 0, 0.05, 0, 0;
  Vec6 n;
  // L = 1: faces at +-1: x: 1 - 0.3 - 0.1, rx: 1 - 0.05, ry: 1 - 0.2.
  EXPECT_NEAR(capacity_margin(W, b, req, 1.0, &n), 0.6, 1e-12);
  EXPECT_NEAR(n[0], 1.0, 1e-12);  // limited by the +x face
  // L = 2: the moment faces move to +-1/2 and the moments halve: ry 0.5 - 0.1 = 0.4.
  EXPECT_NEAR(capacity_margin(W, b, req, 2.0, &n), 0.4, 1e-12);
  EXPECT_NEAR(n[4], -1.0, 1e-12);
  // Per-cable bounds: cable 6 (-x) limited to [0, 0.2] moves the -x face to -0.2: the x range is
  // [-0.2, 1], centre 0.4, half width 0.6, margin 0.6 - |0.3 - 0.4| - 0.1 = 0.4.
  b.hi[6] = 0.2;
  req.nominal[4] = 0.0;
  EXPECT_NEAR(capacity_margin(W, b, req, 1.0), 0.4, 1e-12);
  // Outside: the nominal beyond the +x face by 0.5 (and the box 0.1 more).
  req.nominal[0] = 1.5;
  EXPECT_NEAR(capacity_margin(W, b, req, 1.0), 0.6 - 1.1 - 0.1, 1e-12);
}

// The margin s is the radius of the largest ball about the required set within the available
// set, checked with the tension LP (tension_slack >= 0 <=> the wrench is available): every
// vertex plus 0.999 s u is available, and the limiting vertex plus 1.001 s n is not.
TEST(WorkspaceMetrics, CapacityMarginIsTheLargestBallByTheTensionLp) {
  const RobotModel robot(default_robot_params());
  const TensionBounds& tb = robot.tension_bounds();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  int checked_inside = 0, checked_outside = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Pose x = trial == 0 ? Pose{} : test::random_pose(rng, 0.2);
    const Mat6M W = structure_at(robot, x);
    const double L = trial % 2 ? 0.1 : 0.5;
    Vec6 S;
    S << 1, 1, 1, 1 / L, 1 / L, 1 / L;
    const WrenchSet req = gravity_wrench_set(robot, x.R_world_platform, box(5.0, 0.5));
    Vec6 n;
    const double s = capacity_margin(W, tb, req, L, &n);
    if (!std::isfinite(s)) continue;
    // The vertex of the required box farthest along n (scaled coordinates).
    Vec6 v = S.cwiseProduct(req.nominal);
    for (int k = 0; k < 6; ++k) v[k] += (n[k] >= 0 ? 1.0 : -1.0) * S[k] * req.half_range[k];
    auto slack = [&](const Vec6& scaled_w) {
      return tension_slack(W, scaled_w.cwiseQuotient(S), tb);
    };
    if (s > 1e-3) {
      ++checked_inside;
      EXPECT_GE(slack(v + 0.999 * s * n), -1e-9) << trial;
      EXPECT_LT(slack(v + 1.001 * s * n), 0.0) << trial;
      for (int k = 0; k < 20; ++k) {
        Vec6 u;
        for (int j = 0; j < 6; ++j) u[j] = g(rng);
        Vec6 vk = S.cwiseProduct(req.nominal);
        for (int j = 0; j < 6; ++j)
          vk[j] += ((k >> (j % 3)) & 1 ? 1.0 : -1.0) * S[j] * req.half_range[j];
        EXPECT_GE(slack(vk + 0.999 * s * u.normalized()), -1e-9) << trial;
      }
    } else if (s < -1e-3) {
      ++checked_outside;
      EXPECT_LT(slack(v), 0.0) << trial;  // the limiting vertex is not available
    }
    // Both say whether the required set lies in the available set.
    const double wm = wrench_set_margin(W, req, tb);
    if (std::abs(s) > 1e-6 && std::abs(wm) > 1e-6) {
      EXPECT_EQ(s > 0, wm > 0) << trial;
    }
  }
  EXPECT_GT(checked_inside, 5);
  EXPECT_GT(checked_outside, 0);
}

TEST(WorkspaceMetrics, PerCableTensionBoundsAreUsed) {
  RobotParams p = default_robot_params();
  const RobotModel uniform(p);
  p.cable_limits.assign(8, CableLimits{});
  p.cable_limits[2].t_max_N = 40.0;
  p.cable_limits[5].t_min_N = 20.0;
  const RobotModel limited(p);
  ASSERT_EQ(limited.tension_bounds().hi[2], 40.0);
  KinematicsData kd(limited);
  const Vec6 half = box(10, 1);
  const PoseCapability c = evaluate_pose(limited, Pose{}, half, kd);
  const Mat6M W = structure_matrix(kd);
  const WrenchSet set = gravity_wrench_set(limited, Mat3::Identity(), half);
  double min_vertex = 1e300;
  for (int v = 0; v < 64; ++v) {
    Vec6 d;
    for (int k = 0; k < 6; ++k) d[k] = ((v >> k) & 1) ? half[k] : -half[k];
    min_vertex = std::min(min_vertex, tension_slack(W, set.nominal + d, limited.tension_bounds()));
  }
  EXPECT_NEAR(c.margin_N, min_vertex, 1e-9);
  KinematicsData kd_u(uniform);
  EXPECT_LT(c.margin_N, evaluate_pose(uniform, Pose{}, half, kd_u).margin_N - 1.0);
  // The capacity margin sees them too: a narrower box of tensions is a smaller zonotope.
  EXPECT_LT(capacity_margin(W, limited.tension_bounds(), set, 0.1),
            capacity_margin(W, uniform.tension_bounds(), set, 0.1));
}

TEST(WorkspaceMetrics, CableLengthLimitsMakeAPoseInfeasible) {
  RobotParams p = default_robot_params();
  const VecM L_home = cable_lengths(RobotModel(p), Pose{});
  p.cable_limits.assign(8, CableLimits{});
  p.cable_limits[0].length_max_m = L_home[0] - 0.01;
  p.cable_limits[3].length_min_m = L_home[3] + 0.01;
  const RobotModel robot(p);
  KinematicsData kd(robot);
  const PoseCapability c = evaluate_pose(robot, Pose{}, box(10, 1), kd);
  EXPECT_EQ(c.cables_outside_length, 2);
  EXPECT_GT(c.margin_N, 0.0);  // wrench-feasible, but not feasible
  EXPECT_FALSE(c.feasible);
  // The CSV column.
  ScanOptions so;
  so.metrics = true;
  const ScanResult s = scan_positions(robot, Vec3::Zero(), Vec3::Zero(), {1, 1, 1},
                                      Mat3::Identity(), box(10, 1), so);
  std::ostringstream os;
  write_scan_csv(os, s, true);
  const std::string text = os.str();
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "x_m,y_m,z_m,rx_rad,ry_rad,rz_rad,full_rank,wrench_closure,feasible,margin_N,"
            "lengths_ok,interference,cable_cable,cable_platform,capacity_margin_N,"
            "tension_factor,cond_W");
  std::vector<std::string> cols;
  std::istringstream row(text.substr(text.find('\n') + 1));
  for (std::string f; std::getline(row, f, ',');) cols.push_back(f);
  ASSERT_EQ(cols.size(), 17u);
  EXPECT_EQ(cols[8], "0");   // feasible
  EXPECT_EQ(cols[10], "0");  // lengths_ok
  EXPECT_GT(std::stod(cols[9]), 0.0);
}

TEST(WorkspaceMetrics, InterferenceSolidIsTheAnchorHull) {
  const RobotModel kntu(default_robot_params());
  const InterferenceOptions a = workspace_interference_options(kntu);
  ASSERT_EQ(a.num_planes, 6);  // anchors on the cube's corners: the cube
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(a.plane_offset_m[static_cast<std::size_t>(k)], 0.1, 1e-15);
  const RobotModel ipa3 =
      load_robot(std::string(CDPR_SOURCE_DIR) + "/studies/robots/ipanema3.json");
  const InterferenceOptions b = workspace_interference_options(ipa3);
  EXPECT_GE(b.num_planes, 6);
  // The metrics report the same interference as the check itself.
  KinematicsData kd(ipa3);
  PoseCapability c;
  const PoseMetrics pm = evaluate_pose_metrics(ipa3, Pose{}, box(10, 1), b, MetricOptions{}, kd, c);
  const InterferenceResult direct = check_interference(ipa3, Pose{}, kd, b);
  EXPECT_EQ(pm.interference.cable_cable, direct.cable_cable);
  EXPECT_EQ(pm.interference.cable_platform, direct.cable_platform);
  EXPECT_EQ(direct.cable_platform, 0);  // at home every cable leaves the hull outward
}

TEST(WorkspaceMetrics, SymmetricCentreMetrics) {
  const RobotModel robot(sign_symmetric_params());
  KinematicsData kd(robot);
  PoseCapability c;
  MetricOptions mo;
  mo.characteristic_length_m = 1.0;
  const PoseMetrics pm = evaluate_pose_metrics(robot, Pose{}, box(10, 1),
                                               workspace_interference_options(robot), mo, kd, c);
  EXPECT_TRUE(c.wrench_closure);
  EXPECT_NEAR(pm.tension_factor, 1.0, 1e-9);
  EXPECT_NEAR(pm.cond_W, condition_number(structure_matrix(kd), 1.0), 1e-12);
  EXPECT_EQ(characteristic_length(robot, MetricOptions{}), robot.params().platform_half_size_m);
}

TEST(WorkspaceMetrics, ConeRotationsCoverTheCone) {
  EXPECT_NEAR(max_edge_angle(icosphere(0)), std::atan(2.0), 1e-12);  // icosahedron
  const Mat3 R0 = exp_so3(Vec3(0.1, -0.2, 0.3));
  ConeSampling cone;
  cone.half_angle_rad = 0.4;
  const std::vector<Mat3> rs = cone_rotations(R0, cone);
  ASSERT_EQ(rs.size(), 1u + 42u * 2u);
  EXPECT_EQ(rs[0], R0);
  double widest = 0.0;
  for (const Mat3& R : rs) widest = std::max(widest, log_so3(R0.transpose() * R).norm());
  EXPECT_NEAR(widest, 0.4, 1e-12);
  cone.half_angle_rad = 0.0;
  EXPECT_EQ(cone_rotations(R0, cone).size(), 1u);
  cone.half_angle_rad = -0.1;
  EXPECT_THROW(cone_rotations(R0, cone), std::invalid_argument);
}

TEST(WorkspaceMetrics, TotalOrientationIsTheConjunctionOverTheCone) {
  const RobotModel robot(default_robot_params());
  const Vec3 lo(-0.8, -1.6, -0.3), hi(0.8, 1.6, 0.3);
  ConeSampling cone;
  cone.half_angle_rad = 0.2;
  cone.axis_level = 0;
  const ScanResult plain = scan_positions(robot, lo, hi, {5, 7, 3}, Mat3::Identity(), box(10, 1));
  const ScanResult total =
      scan_total_orientation(robot, lo, hi, {5, 7, 3}, Mat3::Identity(), cone, box(10, 1));
  ASSERT_EQ(total.rows.size(), plain.rows.size());
  const std::vector<Mat3> rs = cone_rotations(Mat3::Identity(), cone);
  KinematicsData kd(robot);
  for (std::size_t k = 0; k < total.rows.size(); ++k) {
    // The conjunction of the tension LP's verdicts (evaluate_pose), an independent judge.
    bool all = true;
    double worst = 1e300;
    for (const Mat3& R : rs) {
      Pose x = total.rows[k].pose;
      x.R_world_platform = R;
      all = all && evaluate_pose(robot, x, box(10, 1), kd).feasible;
      inverse_kinematics(robot, x, kd);
      worst = std::min(worst, capacity_margin(structure_matrix(kd), robot.tension_bounds(),
                                              gravity_wrench_set(robot, R, box(10, 1)), 0.1));
    }
    EXPECT_EQ(total.rows[k].capability.feasible, all);
    EXPECT_NEAR(total.rows[k].capability.margin_N, worst, 1e-9);
    if (all) {
      EXPECT_TRUE(plain.rows[k].capability.feasible);
    }
  }
  EXPECT_GT(total.feasible_fraction, 0.0);
  EXPECT_LT(total.feasible_fraction, plain.feasible_fraction);
  cone.half_angle_rad = 0.0;  // no cone: the plain scan
  const ScanResult zero =
      scan_total_orientation(robot, lo, hi, {5, 7, 3}, Mat3::Identity(), cone, box(10, 1));
  EXPECT_EQ(zero.feasible_fraction, plain.feasible_fraction);
}

}  // namespace
}  // namespace cdpr
