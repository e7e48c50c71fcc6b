// Workspace volume and surface (docs/MODEL.md §Workspace metrics) on analytic sets: the
// icosphere's counts, a ball (4/3 pi r^3, 4 pi r^2) with the ray method's second-order
// convergence, a box, the grid's error bound, and grid against ray on the default robot.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <stdexcept>

#include "cdpr/workspace/workspace.hpp"
#include "cdpr/workspace/workspace_volume.hpp"

namespace cdpr {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(WorkspaceVolume, IcosphereCountsAndOrientation) {
  for (int level = 0; level <= 3; ++level) {
    const Icosphere s = icosphere(level);
    const std::size_t f = static_cast<std::size_t>(1) << (2 * level);  // 4^level
    EXPECT_EQ(s.vertices.size(), 10 * f + 2);
    EXPECT_EQ(s.triangles.size(), 20 * f);
    for (const Vec3& v : s.vertices) EXPECT_NEAR(v.norm(), 1.0, 1e-15);
    // Closed and outward: the signed tetrahedra add up to a volume below the ball's, and each
    // is positive.
    double vol = 0.0;
    for (const auto& t : s.triangles) {
      const double d = s.vertices[static_cast<std::size_t>(t[0])].dot(
          s.vertices[static_cast<std::size_t>(t[1])].cross(
              s.vertices[static_cast<std::size_t>(t[2])]));
      EXPECT_GT(d, 0.0);
      vol += d / 6.0;
    }
    EXPECT_LT(vol, 4.0 / 3.0 * kPi);
  }
  EXPECT_THROW(icosphere(-1), std::invalid_argument);
}

// A ball of radius r about c, seen from an off-centre start: errors fall by about 4 per level
// (the triangle size halves): second order in the size.
TEST(WorkspaceVolume, RayVolumeOfABallConvergesAtSecondOrder) {
  const double r = 0.7;
  const Vec3 c(0.1, -0.2, 0.3), start = c + Vec3(0.2, 0.1, -0.15);
  const PointPredicate ball = [&](const Vec3& p) { return (p - c).norm() <= r; };
  RayOptions o;
  o.step_m = 0.05;
  o.max_radius_m = 3.0;
  o.tolerance_m = 1e-9;
  const double V = 4.0 / 3.0 * kPi * r * r * r, S = 4.0 * kPi * r * r;
  double prev_v = 0.0, prev_s = 0.0;
  for (int level = 2; level <= 5; ++level) {
    o.level = level;
    const RayVolume rv = ray_volume(ball, start, o);
    EXPECT_EQ(rv.capped, 0);
    const double ev = V - rv.volume_m3, es = S - rv.surface_m2;
    EXPECT_GT(ev, 0.0);  // an inscribed polyhedron (the vertices lie on the sphere)
    EXPECT_GT(es, 0.0);
    if (level > 2) {
      EXPECT_NEAR(std::log2(prev_v / ev), 2.0, 0.15) << level;
      EXPECT_NEAR(std::log2(prev_s / es), 2.0, 0.15) << level;
    }
    prev_v = ev;
    prev_s = es;
  }
  EXPECT_LT(prev_v / V, 2e-3);
  EXPECT_LT(prev_s / S, 2e-3);
}

TEST(WorkspaceVolume, BoxByRaysAndGrid) {
  const Vec3 lo(-0.3, -0.2, 0.0), hi(0.5, 0.2, 0.6);
  const PointPredicate inside = [&](const Vec3& p) {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  };
  const double V = 0.8 * 0.4 * 0.6, S = 2.0 * (0.8 * 0.4 + 0.8 * 0.6 + 0.4 * 0.6);
  RayOptions o;
  o.level = 5;
  o.step_m = 0.01;
  o.max_radius_m = 2.0;
  o.tolerance_m = 1e-9;
  const RayVolume rv = ray_volume(inside, Vec3(0.1, 0.0, 0.3), o);
  EXPECT_NEAR(rv.volume_m3, V, 1e-2 * V);
  EXPECT_NEAR(rv.surface_m2, S, 2e-2 * S);
  // Cells of 0.1 m aligned with the faces: exact.
  const GridVolume g = grid_volume(inside, Vec3(-0.5, -0.5, -0.5), Vec3(1.0, 0.5, 1.0), 0.1);
  EXPECT_EQ(g.cells, 15L * 10L * 15L);
  EXPECT_EQ(g.inside, 8L * 4L * 6L);
  EXPECT_NEAR(g.volume_m3, V, 1e-12);
}

// Cell centres: every misjudged cell straddles the sphere, so |error| <= S h sqrt(3) / 2... and
// in practice far less; the bound used here is the cells within h sqrt(3) / 2 of the surface.
TEST(WorkspaceVolume, GridVolumeOfABallWithinTheBoundaryShell) {
  const double r = 0.7;
  const PointPredicate ball = [&](const Vec3& p) { return p.norm() <= r; };
  const double V = 4.0 / 3.0 * kPi * r * r * r;
  for (const double h : {0.1, 0.05, 0.025}) {
    const GridVolume g = grid_volume(ball, Vec3::Constant(-1.0), Vec3::Constant(1.0), h);
    const double shell = 0.5 * std::sqrt(3.0) * h;
    const double bound = 4.0 / 3.0 * kPi * (std::pow(r + shell, 3) - std::pow(r - shell, 3));
    EXPECT_LT(std::abs(g.volume_m3 - V), bound) << h;
  }
  EXPECT_THROW(grid_volume(ball, Vec3::Zero(), Vec3::Ones(), 0.0), std::invalid_argument);
}

TEST(WorkspaceVolume, StartOutsideIsAnError) {
  const PointPredicate ball = [](const Vec3& p) { return p.norm() <= 1.0; };
  EXPECT_THROW(ray_volume(ball, Vec3(2, 0, 0), RayOptions{}), std::invalid_argument);
  RayOptions bad;
  bad.step_m = 0.0;
  EXPECT_THROW(ray_volume(ball, Vec3::Zero(), bad), std::invalid_argument);
}

// A tolerance below the rounding of the ray length (1e-300, the smallest double) cannot be
// reached: the bisection stops after its 200 halvings, each ray with at most that many more
// calls of the predicate, and the radius is still the boundary to rounding. 0 is refused.
TEST(WorkspaceVolume, BisectionEndsForAToleranceBelowRounding) {
  std::atomic<long> calls{0};
  const PointPredicate ball = [&calls](const Vec3& p) {
    ++calls;
    return p.norm() <= 1.0;
  };
  for (const double tol : {1e-300, 5e-324}) {
    calls = 0;
    RayOptions o;
    o.level = 1;
    o.step_m = 0.25;
    o.max_radius_m = 2.0;
    o.tolerance_m = tol;
    const RayVolume rv = ray_volume(ball, Vec3::Zero(), o);
    const long rays = static_cast<long>(rv.directions.size());
    // 1 start check, at most 5 march steps (1.25 > 1) and 200 halvings a ray.
    EXPECT_LE(calls.load(), 1 + rays * (5 + 200)) << tol;
    for (const double r : rv.radius_m) EXPECT_NEAR(r, 1.0, 1e-15) << tol;
    EXPECT_TRUE(std::isfinite(rv.volume_m3));
  }
  RayOptions zero;
  zero.tolerance_m = 0.0;
  EXPECT_THROW(ray_volume(ball, Vec3::Zero(), zero), std::invalid_argument);
}

// The ends of `cdpr workspace --mode volume`'s ranges: a step (and grid cell) of the whole
// box diagonal and a tolerance of 1e-12 of the longest ray give finite volumes, the rays
// still within their tolerance of the ball's surface.
TEST(WorkspaceVolume, RangeEndsGiveFiniteVolumes) {
  const PointPredicate ball = [](const Vec3& p) { return p.norm() <= 1.0; };
  const Vec3 lo = Vec3::Constant(-2.0), hi = Vec3::Constant(2.0);
  const double diagonal = (hi - lo).norm();
  RayOptions o;
  o.level = 2;
  o.step_m = diagonal;
  o.max_radius_m = 0.5 * diagonal + diagonal;  // from the centre: half the diagonal, plus a step
  o.tolerance_m = 1e-12 * o.max_radius_m;
  const RayVolume rv = ray_volume(ball, Vec3::Zero(), o);
  EXPECT_TRUE(std::isfinite(rv.volume_m3));
  EXPECT_GT(rv.volume_m3, 3.5);  // 4/3 pi = 4.19 less the icosphere's chords
  for (const double r : rv.radius_m) EXPECT_NEAR(r, 1.0, 1e-11);
  const GridVolume g = grid_volume(ball, lo, hi, diagonal);
  EXPECT_EQ(g.cells, 1);
  EXPECT_TRUE(std::isfinite(g.volume_m3));
  EXPECT_DOUBLE_EQ(g.volume_m3, 64.0);  // the one cell's centre is inside
}

// On a real robot the two methods measure the same set (feasible and within the frame box):
// they agree within the grid's boundary-shell error plus the ray method's own, estimated from
// one more level of refinement.
TEST(WorkspaceVolume, GridAndRayAgreeOnTheDefaultRobot) {
  const RobotModel robot(default_robot_params());
  Vec6 half;
  half << 10, 10, 10, 1, 1, 1;
  const Vec3 hi = robot.params().frame_half_extent_m, lo = -hi;
  const PointPredicate feasible = position_predicate(robot, Mat3::Identity(), half);
  const PointPredicate inside = [&](const Vec3& p) {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all() && feasible(p);
  };
  const double h = 0.05;
  const GridVolume g = grid_volume(inside, lo, hi, h);
  RayOptions o;
  o.step_m = 0.02;
  o.max_radius_m = hi.norm() + 0.1;
  o.tolerance_m = 1e-4;
  o.level = 3;
  const RayVolume r3 = ray_volume(inside, Vec3::Zero(), o);
  o.level = 4;
  const RayVolume r4 = ray_volume(inside, Vec3::Zero(), o);
  const double ray_err = std::abs(r4.volume_m3 - r3.volume_m3);
  const double grid_err = r4.surface_m2 * 0.5 * std::sqrt(3.0) * h;
  EXPECT_GT(g.volume_m3, 0.1 * hi.prod() * 8.0);
  EXPECT_NEAR(g.volume_m3, r4.volume_m3, grid_err + ray_err)
      << "grid " << g.volume_m3 << " ray " << r4.volume_m3 << " surface " << r4.surface_m2;
  // And the plain node-grid scan of today (the tension LP at each node, 700 times dearer) gives
  // the same volume to its own, coarser, resolution of 0.2 m.
  const ScanResult s = scan_positions(robot, lo, hi, {11, 21, 6}, Mat3::Identity(), half);
  EXPECT_NEAR(s.feasible_volume_m3, g.volume_m3, r4.surface_m2 * 0.5 * std::sqrt(3.0) * 0.2);
}

}  // namespace
}  // namespace cdpr
