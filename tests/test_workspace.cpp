// Workspace analysis identities: wrench closure at the centre and its absence for a
// one-sided W; the 64-vertex verdict and margin hold for every wrench inside the box (convexity,
// concavity of the slack); scans and the random feasible poses are consistent and seeded.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "cdpr/workspace/workspace.hpp"
#include "test_util.hpp"

namespace cdpr {
namespace {

Vec6 box(double force_N, double moment_Nm) {
  Vec6 h;
  h << force_N, force_N, force_N, moment_Nm, moment_Nm, moment_Nm;
  return h;
}

TEST(Workspace, WrenchClosureAtHomeNotForOneSidedCables) {
  const RobotModel robot(default_robot_params());
  KinematicsData kd(robot);
  inverse_kinematics(robot, Pose{}, kd);
  const Mat6M W = structure_matrix(kd);
  EXPECT_TRUE(wrench_closure(W));
  // Every cable pulls the platform up: no positive combination can cancel, so no closure.
  Mat6M up = W;
  up.row(2) = W.row(2).cwiseAbs();
  EXPECT_FALSE(wrench_closure(up));
  const PoseCapability c = evaluate_pose(robot, Pose{}, box(10.0, 1.0), kd);
  EXPECT_TRUE(c.full_rank);
  EXPECT_TRUE(c.wrench_closure);
  EXPECT_TRUE(c.feasible);
  EXPECT_GT(c.margin_N, 0.0);
}

// By convexity every wrench in the box of a feasible pose is feasible, and its slack is at
// least the pose margin; the margin is attained (to rounding) at some vertex.
TEST(Workspace, VertexVerdictHoldsInsideTheBox) {
  const RobotModel robot(default_robot_params());
  KinematicsData kd(robot);
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vec6 half = box(20.0, 2.0);
  int feasible_poses = 0, infeasible_poses = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Pose x = test::random_pose(rng);
    const PoseCapability c = evaluate_pose(robot, x, half, kd);
    const Mat6M W = structure_matrix(kd);
    const WrenchSet set = gravity_wrench_set(robot, x.R_world_platform, half);
    double min_vertex = 1e300;
    for (int v = 0; v < 64; ++v) {
      Vec6 d;
      for (int k = 0; k < 6; ++k) d[k] = ((v >> k) & 1) ? half[k] : -half[k];
      min_vertex =
          std::min(min_vertex, tension_slack(W, set.nominal + d, test::bounds(W, 10.0, 500.0)));
    }
    EXPECT_NEAR(c.margin_N, min_vertex, 1e-9);
    if (c.feasible)
      ++feasible_poses;
    else
      ++infeasible_poses;
    for (int s = 0; s < 20; ++s) {
      Vec6 d;
      for (int k = 0; k < 6; ++k) d[k] = half[k] * u(rng);
      const Vec6 F = set.nominal + d;
      EXPECT_GE(tension_slack(W, F, test::bounds(W, 10.0, 500.0)), c.margin_N - 1e-9);
      if (c.feasible) {
        VecM t;
        EXPECT_EQ(tension_method("exact").solve(W, F, test::bounds(W, 10.0, 500.0), t).status,
                  TdStatus::Optimal);
      }
    }
  }
  EXPECT_GT(feasible_poses, 20);
  EXPECT_GT(infeasible_poses, 20);
}

TEST(Workspace, PositionScanIsConsistent) {
  const RobotModel robot(default_robot_params());
  const Vec3 lo(-0.8, -1.6, -0.3), hi(0.8, 1.6, 0.3);
  const ScanResult s = scan_positions(robot, lo, hi, {5, 9, 3}, Mat3::Identity(), box(10, 1));
  ASSERT_EQ(s.rows.size(), 5u * 9u * 3u);
  KinematicsData kd(robot);
  int feasible = 0;
  for (const ScanRow& r : s.rows) {
    const PoseCapability c = evaluate_pose(robot, r.pose, box(10, 1), kd);
    EXPECT_EQ(c.feasible, r.capability.feasible);  // the parallel scan equals a serial one
    EXPECT_EQ(c.feasible, r.capability.margin_N >= 0.0);
    if (r.capability.feasible) {
      EXPECT_TRUE(r.capability.wrench_closure);
      ++feasible;
    }
  }
  EXPECT_DOUBLE_EQ(s.feasible_fraction, feasible / static_cast<double>(s.rows.size()));
  EXPECT_NEAR(s.feasible_volume_m3, s.feasible_fraction * 1.6 * 3.2 * 0.6, 1e-12);
  // The middle of the grid is the home pose, and the corners are near the frame.
  EXPECT_TRUE(s.rows[s.rows.size() / 2].capability.feasible);
  EXPECT_GT(s.feasible_fraction, 0.0);
  EXPECT_LT(s.feasible_fraction, 1.0);

  std::ostringstream os;
  write_scan_csv(os, s);
  std::istringstream is(os.str());
  std::string line;
  std::getline(is, line);
  EXPECT_EQ(line, "x_m,y_m,z_m,rx_rad,ry_rad,rz_rad,full_rank,wrench_closure,feasible,margin_N");
  int n = 0;
  while (std::getline(is, line)) ++n;
  EXPECT_EQ(n, static_cast<int>(s.rows.size()));
}

TEST(Workspace, OrientationScanShrinksWithAngle) {
  const RobotModel robot(default_robot_params());
  const ScanResult small = scan_orientations(robot, Vec3::Zero(), 0.05, 3, box(10, 1));
  const ScanResult large = scan_orientations(robot, Vec3::Zero(), 0.8, 3, box(10, 1));
  ASSERT_EQ(small.rows.size(), 27u);
  EXPECT_DOUBLE_EQ(small.feasible_fraction, 1.0);
  EXPECT_LT(large.feasible_fraction, 1.0);
  EXPECT_TRUE(large.rows[13].capability.feasible);  // phi = 0
}

TEST(Workspace, RandomFeasiblePosesAreFeasibleAndSeeded) {
  const RobotModel robot(default_robot_params());
  const Vec3 lo(-0.5, -1.0, -0.2), hi(0.5, 1.0, 0.2);
  const auto a = random_feasible_poses(robot, 50, 11, lo, hi, 0.3, box(10, 1));
  const auto b = random_feasible_poses(robot, 50, 11, lo, hi, 0.3, box(10, 1));
  const auto c = random_feasible_poses(robot, 50, 12, lo, hi, 0.3, box(10, 1));
  ASSERT_EQ(a.size(), 50u);
  KinematicsData kd(robot);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_TRUE(evaluate_pose(robot, a[k], box(10, 1), kd).feasible);
    EXPECT_EQ(a[k].p_world, b[k].p_world);
    EXPECT_EQ(a[k].R_world_platform, b[k].R_world_platform);
    EXPECT_TRUE(((a[k].p_world - lo).array() >= 0).all() &&
                ((hi - a[k].p_world).array() >= 0).all());
  }
  EXPECT_NE(a[0].p_world, c[0].p_world);
  // An impossible request is an error at the boundary, not an endless loop.
  EXPECT_THROW(random_feasible_poses(robot, 1, 1, lo, hi, 0.3, box(1e4, 1e3)), std::runtime_error);
}

// The CLI writes the CSV by rename: the file appears whole and no temporary is left behind.
TEST(Workspace, CliWritesCsv) {
  const std::string cli = CDPR_CLI;
  if (!std::ifstream(cli)) GTEST_SKIP() << "cdpr not built: " << cli;
  // A folder of its own, so that listing it after the run shows every file the writer made.
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("cdpr_ws_cli_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string out = (dir / "ws_scan.csv").string();
  const std::string cmd = cli + " workspace " + std::string(CDPR_SOURCE_DIR) +
                          "/studies/robots/kntu_cdrpm.json --n 3,3,3 --out " + out + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream is(out);
  ASSERT_TRUE(is.good());
  std::string line;
  int n = 0;
  while (std::getline(is, line)) ++n;
  EXPECT_EQ(n, 28);
  // write_file_atomic writes <path>.tmp.<pid> and renames it: nothing else may be left over.
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"ws_scan.csv"});
  for (const std::string& name : names)
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "left-over temporary file " << name;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cdpr
