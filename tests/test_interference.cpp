// Interference (docs/MODEL.md §Interference): segment-segment distances against hand-computed
// cases (crossing, parallel, skew, degenerate) and a brute-force search, segment-box crossing,
// and the per-pose check on robots whose cables touch, cross the platform, or are clear.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cdpr/trajectory/trajectory.hpp"
#include "cdpr/workspace/interference.hpp"

namespace cdpr {
namespace {

TEST(SegmentDistance, CrossingSegmentsAreAtZero) {
  double s = -1, t = -1;
  EXPECT_EQ(segment_distance(Vec3(-1, 0, 0), Vec3(1, 0, 0), Vec3(0, -1, 0), Vec3(0, 1, 0), &s, &t),
            0.0);
  EXPECT_EQ(s, 0.5);
  EXPECT_EQ(t, 0.5);
  // Crossing off the middle: (-1,0,0)-(3,0,0) meets (0.5,-3,0)-(0.5,1,0) at s = 3/8, t = 3/4.
  EXPECT_NEAR(
      segment_distance(Vec3(-1, 0, 0), Vec3(3, 0, 0), Vec3(0.5, -3, 0), Vec3(0.5, 1, 0), &s, &t),
      0.0, 1e-16);
  EXPECT_NEAR(s, 0.375, 1e-16);
  EXPECT_NEAR(t, 0.75, 1e-16);
}

TEST(SegmentDistance, ParallelSegmentsAtAKnownDistance) {
  // Overlapping, offset by (0, 0.3, 0.4): distance 0.5, both directions.
  const Vec3 p0(0, 0, 0), p1(1, 0, 0), off(0, 0.3, 0.4);
  EXPECT_NEAR(segment_distance(p0, p1, Vec3(0.2, 0, 0) + off, Vec3(1.5, 0, 0) + off), 0.5, 1e-15);
  EXPECT_NEAR(segment_distance(p0, p1, Vec3(1.5, 0, 0) + off, Vec3(0.2, 0, 0) + off), 0.5, 1e-15);
  // Collinear-direction but disjoint: the gap between the nearest ends, sqrt(1 + 0.25).
  EXPECT_NEAR(segment_distance(p0, p1, Vec3(2, 0, 0) + off, Vec3(3, 0, 0) + off), std::sqrt(1.25),
              1e-15);
  EXPECT_NEAR(segment_distance(p0, p1, Vec3(-3, 0, 0) + off, Vec3(-2, 0, 0) + off), std::sqrt(4.25),
              1e-15);
  // Collinear and overlapping: 0.
  EXPECT_EQ(segment_distance(p0, p1, Vec3(0.5, 0, 0), Vec3(2, 0, 0)), 0.0);
}

// The x axis and the line (0, u, 1 + u): normal n = (0, -1, 1), distance |(0,0,1) . n| / |n| =
// 1 / sqrt 2 at the origin and at (0, -1/2, 1/2) (u = -1/2).
TEST(SegmentDistance, SkewSegmentsByHand) {
  double s, t;
  const double d =
      segment_distance(Vec3(-1, 0, 0), Vec3(1, 0, 0), Vec3(0, -1, 0), Vec3(0, 1, 2), &s, &t);
  EXPECT_NEAR(d, 1.0 / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(s, 0.5, 1e-15);
  EXPECT_NEAR(t, 0.25, 1e-15);
  // The same lines with the second segment only u in [0, 1]: its end (0, 0, 1) is closest, at
  // distance sqrt(u^2 + (1 + u)^2) = 1 from the x axis.
  EXPECT_NEAR(segment_distance(Vec3(-1, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), Vec3(0, 1, 2)), 1.0,
              1e-15);
}

TEST(SegmentDistance, DegenerateSegments) {
  // Point to point, point to segment (both orders), point beyond the end.
  EXPECT_NEAR(segment_distance(Vec3(1, 2, 3), Vec3(1, 2, 3), Vec3(1, 2, 4), Vec3(1, 2, 4)), 1.0,
              1e-15);
  EXPECT_NEAR(segment_distance(Vec3(0.5, 2, 0), Vec3(0.5, 2, 0), Vec3(0, 0, 0), Vec3(1, 0, 0)), 2.0,
              1e-15);
  EXPECT_NEAR(segment_distance(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 2, 0), Vec3(0.5, 2, 0)), 2.0,
              1e-15);
  EXPECT_NEAR(segment_distance(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(4, 4, 0), Vec3(4, 4, 0)), 5.0,
              1e-15);
}

// Random segments, including nearly parallel ones: the distance is attained (it equals the
// distance of the returned points) and no point pair of a fine grid is closer; the grid's
// minimum exceeds the true one by at most half a grid step times the two lengths.
TEST(SegmentDistance, AgreesWithABruteForceSearch) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 300; ++k) {
    const Vec3 p0(u(rng), u(rng), u(rng)), p1(u(rng), u(rng), u(rng));
    Vec3 q0(u(rng), u(rng), u(rng)), q1(u(rng), u(rng), u(rng));
    if (k % 3 == 0) {  // nearly parallel to the first
      q0 = p0 + Vec3(u(rng), u(rng), u(rng)) * 0.3;
      q1 = q0 + (p1 - p0) * (1.0 + 0.5 * u(rng)) + 1e-7 * Vec3(u(rng), u(rng), u(rng));
    }
    double s, t;
    const double d = segment_distance(p0, p1, q0, q1, &s, &t);
    ASSERT_GE(s, 0.0);
    ASSERT_LE(s, 1.0);
    ASSERT_GE(t, 0.0);
    ASSERT_LE(t, 1.0);
    EXPECT_NEAR(d, ((p0 + s * (p1 - p0)) - (q0 + t * (q1 - q0))).norm(), 1e-14);
    const int n = 400;
    double grid = INFINITY;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        const double si = double(i) / n, tj = double(j) / n;
        grid = std::min(grid, ((p0 + si * (p1 - p0)) - (q0 + tj * (q1 - q0))).norm());
      }
    EXPECT_LE(d, grid + 1e-14) << k;
    EXPECT_GE(d, grid - 0.5 / n * ((p1 - p0).norm() + (q1 - q0).norm()) - 1e-14) << k;
  }
}

TEST(SegmentBox, ThroughClearAndTouching) {
  const Vec3 c(0, 0, 0), h(0.1, 0.1, 0.1);
  EXPECT_TRUE(segment_crosses_box(Vec3(-1, 0, 0), Vec3(1, 0, 0), c, h));       // through
  EXPECT_TRUE(segment_crosses_box(Vec3(-1, -1, -1), Vec3(1, 1, 1), c, h));     // diagonal
  EXPECT_TRUE(segment_crosses_box(Vec3(0, 0, 0), Vec3(0.01, 0, 0), c, h));     // inside
  EXPECT_FALSE(segment_crosses_box(Vec3(-1, 0.2, 0), Vec3(1, 0.2, 0), c, h));  // clear (above)
  EXPECT_FALSE(segment_crosses_box(Vec3(-1, 0, 0), Vec3(-0.2, 0, 0), c, h));   // stops short
  EXPECT_FALSE(segment_crosses_box(Vec3(-1, 0.1, 0), Vec3(1, 0.1, 0), c, h));  // along a face
  // Ending at a corner from outside: touches only there.
  EXPECT_FALSE(segment_crosses_box(Vec3(1, 2, 0.5), Vec3(0.1, 0.1, 0.1), c, h));
  // Reaching the far corner through the box: a crossing, also short of the end.
  EXPECT_TRUE(segment_crosses_box(Vec3(1, 1, 1), Vec3(-0.1, -0.1, -0.1), c, h, 1.0 - 1e-6));
  // An off-centre box.
  EXPECT_TRUE(segment_crosses_box(Vec3(5, -1, 0), Vec3(5, 1, 0), Vec3(5, 0, 0), h));
}

// At home the default robot's cables run outward from the platform corners: no interference,
// and the closest pairs are neighbours differing in one coordinate's sign, whose segments lie
// on either side of that coordinate plane at |x| >= 0.1: distance 0.2 at the platform ends.
TEST(Interference, DefaultRobotAtHomeIsClear) {
  const RobotModel robot(default_robot_params());
  KinematicsData kd(robot);
  const Pose home;
  inverse_kinematics(robot, home, kd);
  const InterferenceResult r =
      check_interference(robot, home, kd, default_interference_options(robot));
  EXPECT_FALSE(r.any());
  EXPECT_EQ(r.cables, 0u);
  EXPECT_NEAR(r.min_distance_m, 0.2, 1e-15);
  const int diff = r.closest_i ^ r.closest_j;
  EXPECT_TRUE(diff == 1 || diff == 2 || diff == 4) << r.closest_i << " " << r.closest_j;
  // Cables of 0.1 m radius (diameter 0.2 m) touch there: every such pair counts, and each cable
  // has three such neighbours, 8 * 3 / 2 = 12 pairs.
  const InterferenceResult thick =
      check_interference(robot, home, kd, default_interference_options(robot, 0.1 + 1e-9));
  EXPECT_EQ(thick.cable_cable, 12);
  EXPECT_EQ(thick.cables, 0xFFu);
}

// Without a radius the check takes each cable's own, half its diameter in the robot. Cable 0
// has three neighbours at 0.2 m (above); with the others at the default 2 mm diameter, cable 0
// of radius 0.199 m + 2 nm touches all three, and of radius 0.199 m - 2 nm none.
TEST(Interference, PerCableDiametersFromTheRobot) {
  for (const double eps : {2e-9, -2e-9}) {
    RobotParams p = default_robot_params();
    p.cable_limits.assign(p.frame_anchors_m.size(), CableLimits{});
    p.cable_limits[0].diameter_m = 2.0 * (0.2 - 0.5 * p.cable_diameter_m + eps);
    const RobotModel robot(p);
    KinematicsData kd(robot);
    inverse_kinematics(robot, Pose{}, kd);
    const InterferenceOptions o = default_interference_options(robot);
    EXPECT_DOUBLE_EQ(o.cable_radius_m[1], 0.5 * p.cable_diameter_m);
    const InterferenceResult r = check_interference(robot, Pose{}, kd, o);
    EXPECT_EQ(r.cable_cable, eps > 0 ? 3 : 0) << eps;
    EXPECT_EQ(r.cables, eps > 0 ? 0x17u : 0u) << eps;
  }
}

// Swapping the frame anchors of cables 0 and 1 (mirror images in x = 0) makes them cross at
// s = t = 1/11: (-0.1 + 1.1 s) = (0.1 - 1.1 s).
TEST(Interference, CrossedCablesTouch) {
  RobotParams p = default_robot_params();
  std::swap(p.frame_anchors_m[0], p.frame_anchors_m[1]);
  const RobotModel robot(p);
  KinematicsData kd(robot);
  inverse_kinematics(robot, Pose{}, kd);
  const InterferenceResult r =
      check_interference(robot, Pose{}, kd, default_interference_options(robot));
  EXPECT_EQ(r.cable_cable, 1);
  EXPECT_EQ(r.closest_i, 0);
  EXPECT_EQ(r.closest_j, 1);
  EXPECT_NEAR(r.min_distance_m, 0.0, 1e-15);
  EXPECT_EQ(r.cables & 3u, 3u);
}

// Moving cable 0's frame anchor to near the opposite corner makes it run from its platform
// corner (-0.1, -0.1, -0.1) straight through the platform.
TEST(Interference, CableThroughThePlatform) {
  RobotParams p = default_robot_params();
  p.frame_anchors_m[0] = Vec3(0.9, 1.9, 0.45);
  const RobotModel robot(p);
  KinematicsData kd(robot);
  inverse_kinematics(robot, Pose{}, kd);
  const InterferenceResult r =
      check_interference(robot, Pose{}, kd, default_interference_options(robot));
  EXPECT_EQ(r.cable_platform, 1);
  EXPECT_TRUE(r.cables & 1u);
  // The same check in a moved and turned pose: the box moves with the platform.
  Pose x;
  x.p_world = Vec3(0.05, -0.1, 0.02);
  x.R_world_platform = Eigen::AngleAxisd(0.1, Vec3(0.3, 0.4, 0.5).normalized()).toRotationMatrix();
  inverse_kinematics(robot, x, kd);
  EXPECT_EQ(check_interference(robot, x, kd, default_interference_options(robot)).cable_platform,
            1);
  // The platform as its anchors' bounding box gives the same box here.
  const InterferenceOptions ab = anchor_box_interference_options(robot);
  EXPECT_NEAR((ab.box_half_m - Vec3::Constant(0.1)).norm(), 0.0, 1e-16);
  EXPECT_EQ(check_interference(robot, x, kd, ab).cable_platform, 1);
}

// The hull of the default robot's anchors (the cube's corners) is the cube: 6 planes at 0.1 m,
// and on random poses and anchor layouts the same verdicts as the box.
TEST(Interference, HullOfCubeCornersIsTheCube) {
  const RobotModel robot(default_robot_params());
  const InterferenceOptions h = hull_interference_options(robot);
  ASSERT_EQ(h.num_planes, 6);
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(h.plane_offset_m[static_cast<std::size_t>(k)], 0.1, 1e-15);
    EXPECT_NEAR(h.plane_normal[static_cast<std::size_t>(k)].cwiseAbs().maxCoeff(), 1.0, 1e-15);
  }
  const InterferenceOptions box = default_interference_options(robot);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int crossings = 0;
  for (int trial = 0; trial < 300; ++trial) {
    RobotParams p = default_robot_params();
    for (Vec3& a : p.frame_anchors_m) a = Vec3(1.0 * u(rng), 2.0 * u(rng), 0.5 * u(rng));
    const RobotModel r(p);
    Pose x;
    x.p_world = Vec3(0.1 * u(rng), 0.1 * u(rng), 0.05 * u(rng));
    x.R_world_platform = exp_so3(Vec3(0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng)));
    KinematicsData kd(r);
    inverse_kinematics(r, x, kd);
    const InterferenceResult a = check_interference(r, x, kd, box);
    const InterferenceResult b = check_interference(r, x, kd, hull_interference_options(r));
    EXPECT_EQ(a.cable_platform, b.cable_platform) << "trial " << trial;
    EXPECT_EQ(a.cables, b.cables) << "trial " << trial;
    crossings += b.cable_platform;
  }
  EXPECT_GT(crossings, 50);  // the comparison saw crossings, not only clear poses
}

TEST(SegmentPolytope, ThroughClearAndTouching) {
  // The unit cube as a polytope, and a tetrahedron x, y, z > 0, x + y + z < 1.
  RobotParams p = default_robot_params();
  InterferenceOptions cube = hull_interference_options(RobotModel(p));
  const double s = 0.0;
  EXPECT_TRUE(segment_crosses_polytope(Vec3(-1, 0, 0), Vec3(1, 0, 0), cube, s));
  EXPECT_TRUE(segment_crosses_polytope(Vec3(0, 0, 0), Vec3(0.01, 0, 0), cube, s));  // inside
  EXPECT_FALSE(segment_crosses_polytope(Vec3(-1, 0.2, 0), Vec3(1, 0.2, 0), cube, s));
  EXPECT_FALSE(segment_crosses_polytope(Vec3(-1, 0.1, 0), Vec3(1, 0.1, 0), cube, s));  // a face
  EXPECT_FALSE(segment_crosses_polytope(Vec3(1, 2, 0.5), Vec3(0.1, 0.1, 0.1), cube, s));
  InterferenceOptions tet;
  tet.num_planes = 4;
  tet.plane_normal = {Vec3(-1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, -1),
                      Vec3(1, 1, 1) / std::sqrt(3.0)};
  tet.plane_offset_m = {0.0, 0.0, 0.0, 1.0 / std::sqrt(3.0)};
  EXPECT_TRUE(segment_crosses_polytope(Vec3(0.2, 0.2, -1), Vec3(0.2, 0.2, 1), tet, s));
  EXPECT_TRUE(segment_crosses_polytope(Vec3(0.4, 0.4, -1), Vec3(0.4, 0.4, 1.4), tet, s));
  // Ending on the slanted face at (0.4, 0.4, 0.2) from outside (x + y + z > 1 before): clear.
  EXPECT_FALSE(segment_crosses_polytope(Vec3(1, 1, 1), Vec3(0.4, 0.4, 0.2), tet, 1e-12));
  EXPECT_FALSE(segment_crosses_polytope(Vec3(0.5, 0.5, -1), Vec3(0.5, 0.5, 1), tet, s));
}

// Anchors that are not a box's corners (IPAnema 3's, studies/robots/ipanema3.json: two
// quadrilaterals of different size 2 mm out of level) lie inside their bounding box, so every cable
// "crosses" the box at home; they are all on the surface of their hull, so at home, with the cables
// running outward, none crosses the hull. A cable led back across the platform still does.
TEST(Interference, HullOfAnchorsThatAreNotBoxCorners) {
  RobotParams p = default_robot_params();
  p.platform_anchors_m = {Vec3(-0.07, 0.648, -0.26),  Vec3(0.06, 0.648, -0.262),
                          Vec3(0.06, -0.651, -0.262), Vec3(-0.07, -0.651, -0.26),
                          Vec3(-0.085, 0.748, 0.261), Vec3(0.095, 0.749, 0.26),
                          Vec3(0.095, -0.745, 0.26),  Vec3(-0.085, -0.746, 0.261)};
  p.platform_half_size_m = 0.8;
  p.frame_half_extent_m = Vec3(8, 8, 4);
  p.frame_anchors_m.clear();
  for (const Vec3& b : p.platform_anchors_m)  // each frame anchor straight out from its anchor
    p.frame_anchors_m.push_back(Vec3(b.x() * 60.0, b.y() * 8.0, b.z() * 12.0));
  const RobotModel robot(p);
  KinematicsData kd(robot);
  inverse_kinematics(robot, Pose{}, kd);
  EXPECT_GT(
      check_interference(robot, Pose{}, kd, anchor_box_interference_options(robot)).cable_platform,
      0);
  const InterferenceOptions h = hull_interference_options(robot);
  EXPECT_GE(h.num_planes, 6);
  EXPECT_EQ(check_interference(robot, Pose{}, kd, h).cable_platform, 0);
  // Cable 0's frame anchor moved to the far side: its cable runs through the platform.
  p.frame_anchors_m[0] = Vec3(6.0, -6.0, 3.0);
  const RobotModel crossed(p);
  KinematicsData kc(crossed);  // its own: without pulleys kd.exit is set from the frame anchors
  inverse_kinematics(crossed, Pose{}, kc);
  const InterferenceResult r =
      check_interference(crossed, Pose{}, kc, hull_interference_options(crossed));
  EXPECT_EQ(r.cable_platform, 1);
  EXPECT_TRUE(r.cables & 1u);
}

// Coplanar anchors (IPAnema 1's square plate of 0.12 m, paired cables): a plate 5 % of its
// diagonal thick, so 6 planes, the two faces at +-0.025 * 0.12 sqrt 2. A cable that runs across
// the plate in its plane crosses it; the cables going outward do not.
TEST(Interference, FlatPlatformIsAThinPlate) {
  RobotParams p = default_robot_params();
  const double c = 0.06;
  p.platform_anchors_m = {Vec3(-c, c, 0), Vec3(c, c, 0), Vec3(c, -c, 0), Vec3(-c, -c, 0),
                          Vec3(-c, c, 0), Vec3(c, c, 0), Vec3(c, -c, 0), Vec3(-c, -c, 0)};
  // IPAnema 1's frame (studies/robots/ipanema1.json), whose pairing makes W full rank.
  p.frame_anchors_m = {Vec3(-2, 1.5, 1),  Vec3(2, 1.5, 1),  Vec3(2, -1.5, 1),  Vec3(-2, -1.5, 1),
                       Vec3(-2, 1.5, -1), Vec3(2, 1.5, -1), Vec3(2, -1.5, -1), Vec3(-2, -1.5, -1)};
  p.frame_half_extent_m = Vec3(2, 1.5, 1);
  const RobotModel robot(p);
  const InterferenceOptions h = hull_interference_options(robot);
  ASSERT_EQ(h.num_planes, 6);
  double top = 0.0;
  for (int k = 0; k < 6; ++k)
    if (std::abs(h.plane_normal[static_cast<std::size_t>(k)].z()) > 0.5)
      top = std::max(top, h.plane_offset_m[static_cast<std::size_t>(k)]);
  EXPECT_NEAR(top, 0.025 * 2.0 * c * std::sqrt(2.0), 1e-15);
  KinematicsData kd(robot);
  inverse_kinematics(robot, Pose{}, kd);
  EXPECT_EQ(check_interference(robot, Pose{}, kd, h).cable_platform, 0);
  p.frame_anchors_m[0] = Vec3(2, -2, 0);  // from (-c, c, 0) across the plate's diagonal
  const RobotModel across(p);
  KinematicsData ka(across);
  inverse_kinematics(across, Pose{}, ka);
  EXPECT_EQ(
      check_interference(across, Pose{}, ka, hull_interference_options(across)).cable_platform, 1);
}

// With pulleys the cable starts at the exit point: a check on kd.exit, not on a_i.
TEST(Interference, UsesTheExitPoints) {
  RobotParams p = default_robot_params();
  p.pulleys.resize(p.frame_anchors_m.size());
  PulleyParams q;
  q.radius_m = 0.2;
  q.axis = Vec3::UnitZ();
  p.pulleys[0] = q;
  const RobotModel robot(p);
  KinematicsData kd(robot);
  inverse_kinematics(robot, Pose{}, kd);
  EXPECT_GT((kd.exit.col(0) - robot.frame_anchors().col(0)).norm(), 0.1);
  const InterferenceOptions o = default_interference_options(robot);
  const InterferenceResult r = check_interference(robot, Pose{}, kd, o);
  // Cross-check the closest distance against segment_distance on the exit points.
  double best = INFINITY;
  for (int i = 0; i < 8; ++i)
    for (int j = i + 1; j < 8; ++j)
      best = std::min(best, segment_distance(kd.exit.col(i), kd.exit.col(i) + kd.l.col(i),
                                             kd.exit.col(j), kd.exit.col(j) + kd.l.col(j)));
  EXPECT_EQ(r.min_distance_m, best);
}

// The simulator's opt-in count: holding home with the exact model keeps the platform at home,
// so the default robot never interferes (closest cables 0.2 m apart, as above), and with thick
// cables it interferes at every step. Switching the check on changes no metric.
Scenario hold_home(const RobotParams& p, bool check) {
  Scenario sc;
  sc.plant_robot = std::make_shared<const RobotModel>(p);
  sc.controller_robot = sc.plant_robot;
  sc.controller.type = "integrated";
  sc.trajectory = make_hold(Pose{}, 0.05);
  sc.sim.t_end_s = 0.05;
  sc.sim.dt_s = 1e-3;
  sc.sim.log_rate_hz = 0;
  sc.sim.check_interference = check;
  return sc;
}

TEST(Interference, SimulatorCountsStepsWithInterference) {
  const SimResult off = simulate(hold_home(default_robot_params(), false));
  EXPECT_EQ(off.interference.checked, 0);
  EXPECT_TRUE(std::isnan(off.interference.min_cable_distance_m));
  const SimResult on = simulate(hold_home(default_robot_params(), true));
  EXPECT_EQ(on.interference.checked, on.steps + 1);
  EXPECT_EQ(on.interference.samples, 0);
  EXPECT_NEAR(on.interference.min_cable_distance_m, 0.2, 1e-9);
  EXPECT_EQ(on.metrics.max_position_m, off.metrics.max_position_m);
  EXPECT_EQ(on.metrics.max_tension_N, off.metrics.max_tension_N);
  EXPECT_EQ(on.steps, off.steps);

  // Cables of radius 0.1 m + 1 um touch their neighbours 0.2 m away (as above) at every step.
  Scenario thick = hold_home(default_robot_params(), true);
  thick.sim.interference_cable_radius_m = 0.1 + 1e-6;
  const SimResult x = simulate(thick);
  EXPECT_EQ(x.interference.samples, x.interference.checked);
  EXPECT_EQ(x.interference.cable_cable_samples, x.interference.checked);
  EXPECT_EQ(x.interference.cable_platform_samples, 0);
  EXPECT_EQ(x.metrics.max_position_m, off.metrics.max_position_m);
}

}  // namespace
}  // namespace cdpr
