// Study axis expansion (studies/src/study_spec.cpp): linspace endpoints and even spacing,
// logspace constant ratios, integral linspaces and whole-exponent logspaces as integers (so
// integer fields such as seeds accept them), grid counts (product, last axis fastest) against zip
// counts (lockstep), and workspace_samples: the requested count, reproducible, each sample a pose
// where gravity is held within the tension bounds.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "cdpr/io/robot_json.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/studies/study.hpp"
#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr::study {
namespace {

namespace fs = std::filesystem;

class StudyAxes : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("cdpr_axes_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Spec load(const nlohmann::json& axes, bool validate = false) {
    nlohmann::json spec = {
        {"name", "axes"},
        {"base",
         {{"robot", std::string(CDPR_SOURCE_DIR) + "/studies/robots/kntu_cdrpm.json"},
          {"controller", {{"type", "idc"}}},
          {"simulator", {{"t_end_s", 0.01}}}}},
        {"axes", axes}};
    const fs::path p = dir_ / ("spec" + std::to_string(n_++) + ".json");
    std::ofstream(p) << spec.dump(2);
    return load_spec(p.string(), validate);
  }
  static std::vector<nlohmann::json> values(const Spec& s, std::size_t axis = 0,
                                            std::size_t member = 0) {
    return s.axes.at(axis).values.at(member);
  }

  fs::path dir_;
  int n_ = 0;
};

TEST_F(StudyAxes, LinspaceHitsBothEndpointsWithEvenSpacing) {
  const Spec s = load({{{"path", "trajectory.radius_m"}, {"linspace", {0.1, 0.3, 11}}}});
  const auto v = values(s);
  ASSERT_EQ(v.size(), 11u);
  EXPECT_EQ(v.front().get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(v.back().get<double>(), 0.3);
  for (std::size_t i = 1; i < v.size(); ++i)
    EXPECT_NEAR(v[i].get<double>() - v[i - 1].get<double>(), 0.02, 1e-15) << i;
  // Descending works the same way.
  const auto d = values(load({{{"path", "trajectory.radius_m"}, {"linspace", {0.5, -0.5, 5}}}}));
  ASSERT_EQ(d.size(), 5u);
  for (std::size_t i = 0; i < d.size(); ++i)
    EXPECT_NEAR(d[i].get<double>(), 0.5 - 0.25 * static_cast<double>(i), 1e-15);
  EXPECT_EQ(s.runs.size(), 11u);
}

TEST_F(StudyAxes, LogspaceHasAConstantRatio) {
  const auto v = values(load({{{"path", "simulator.control.rate_hz"}, {"logspace", {3, 6, 7}}}}));
  ASSERT_EQ(v.size(), 7u);
  EXPECT_DOUBLE_EQ(v.front().get<double>(), 1e3);
  EXPECT_DOUBLE_EQ(v.back().get<double>(), 1e6);
  for (std::size_t i = 1; i < v.size(); ++i)
    EXPECT_NEAR(v[i].get<double>() / v[i - 1].get<double>(), std::sqrt(10.0), 1e-12) << i;
  const auto w = values(load({{{"path", "simulator.dt_s"}, {"logspace", {-3, -5, 3}}}}));
  ASSERT_EQ(w.size(), 3u);
  EXPECT_DOUBLE_EQ(w[0].get<double>(), 1e-3);
  EXPECT_DOUBLE_EQ(w[1].get<double>(), 1e-4);
  EXPECT_DOUBLE_EQ(w[2].get<double>(), 1e-5);
}

TEST_F(StudyAxes, IntegralLinspacesAreIntegers) {
  const auto seeds =
      values(load({{{"path", "simulator.control.seed"}, {"linspace", {1, 1000, 1000}}}}));
  ASSERT_EQ(seeds.size(), 1000u);
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    ASSERT_TRUE(seeds[i].is_number_integer()) << i;
    EXPECT_EQ(seeds[i].get<long>(), static_cast<long>(i) + 1);
  }
  // Step 3: integers; step 4.5: not integral, so numbers.
  const auto a = values(load({{{"path", "x"}, {"linspace", {1, 10, 4}}}}));
  ASSERT_EQ(a.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_TRUE(a[i].is_number_integer());
    EXPECT_EQ(a[i].get<long>(), 1 + 3 * static_cast<long>(i));
  }
  const auto b = values(load({{{"path", "x"}, {"linspace", {1, 10, 3}}}}));
  ASSERT_EQ(b.size(), 3u);
  EXPECT_FALSE(b[1].is_number_integer());
  EXPECT_EQ(b[1].get<double>(), 5.5);
  // One value: the start.
  const auto c = values(load({{{"path", "x"}, {"linspace", {7, 9, 1}}}}));
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].get<long>(), 7);
  // And a seed axis passes the per-run scenario check.
  EXPECT_NO_THROW(load({{{"path", "simulator.control.seed"}, {"linspace", {1, 4, 4}}}}, true));
}

TEST_F(StudyAxes, WholeLogspacesAreIntegers) {
  // Exponents 0..3 give 1, 10, 100, 1000, exact integers, so an integer field accepts them.
  const auto v = values(load({{{"path", "simulator.control.seed"}, {"logspace", {0, 3, 4}}}}));
  ASSERT_EQ(v.size(), 4u);
  long expect = 1;
  for (const auto& x : v) {
    EXPECT_TRUE(x.is_number_integer()) << x.dump();
    EXPECT_EQ(x.get<long>(), expect);
    expect *= 10;
  }
  EXPECT_NO_THROW(load({{{"path", "simulator.control.seed"}, {"logspace", {0, 2, 3}}}}, true));
  // Negative or fractional exponents stay numbers.
  EXPECT_FALSE(values(load({{{"path", "x"}, {"logspace", {-2, 0, 3}}}}))[0].is_number_integer());
  EXPECT_FALSE(values(load({{{"path", "x"}, {"logspace", {0, 1, 3}}}}))[1].is_number_integer());
}

TEST_F(StudyAxes, BadCountsAreRejected) {
  for (const double count : {0.0, 2.5, -1.0})
    EXPECT_THROW(load({{{"path", "x"}, {"linspace", {0, 1, count}}}}), ConfigError) << count;
}

TEST_F(StudyAxes, GridMultipliesZipMovesInLockstep) {
  const nlohmann::json a = {{"path", "trajectory.radius_m"}, {"values", {0.1, 0.2, 0.3}}};
  const nlohmann::json b = {{"path", "trajectory.turns"}, {"values", {1, 2, 3, 4}}};
  const nlohmann::json c = {{"path", "trajectory.height_m"}, {"values", {0.0, 0.05, 0.1}}};
  const Spec grid = load({a, b});
  ASSERT_EQ(grid.runs.size(), 12u);
  for (std::size_t r = 0; r < 12; ++r) {  // last axis fastest
    const auto& sc = grid.runs[r].scenario["trajectory"];
    EXPECT_EQ(sc["radius_m"], a["values"][r / 4]) << r;
    EXPECT_EQ(sc["turns"], b["values"][r % 4]) << r;
    EXPECT_EQ(grid.runs[r].id, r);
  }
  const Spec zip = load({{{"zip", {a, c}}}, b});
  ASSERT_EQ(zip.runs.size(), 12u);  // 3 (zipped pair) x 4
  for (std::size_t r = 0; r < 12; ++r) {
    const auto& sc = zip.runs[r].scenario["trajectory"];
    EXPECT_EQ(sc["radius_m"], a["values"][r / 4]) << r;
    EXPECT_EQ(sc["height_m"], c["values"][r / 4]) << r;  // moves with radius_m
  }
  EXPECT_EQ(load({a, c}).runs.size(), 9u);  // the same two as a grid
  EXPECT_EQ(load({{{"zip", {a, c}}}}).runs.size(), 3u);
  EXPECT_EQ(load(nlohmann::json::array()).runs.size(), 1u);  // no axes: the base alone
  // Distinct runs have distinct scenarios, hence distinct hashes.
  std::set<std::string> hashes;
  for (const cdpr::study::Run& r : grid.runs) hashes.insert(r.hash);
  EXPECT_EQ(hashes.size(), 12u);
}

TEST_F(StudyAxes, WorkspaceSamplesAreFeasibleAndReproducible) {
  const nlohmann::json ax = {
      {"path", "trajectory.p0_m"},
      {"workspace_samples",
       {{"count", 25}, {"seed", 4}, {"wrench_box", {5, 5, 5, 0.5, 0.5, 0.5}}}}};
  const auto v = values(load(nlohmann::json::array({ax})));
  ASSERT_EQ(v.size(), 25u);
  EXPECT_EQ(values(load(nlohmann::json::array({ax}))), v);  // same seed, same samples
  nlohmann::json other = ax;
  other["workspace_samples"]["seed"] = 5;
  EXPECT_NE(values(load(nlohmann::json::array({other}))), v);

  const RobotModel robot =
      load_robot(std::string(CDPR_SOURCE_DIR) + "/studies/robots/kntu_cdrpm.json");
  KinematicsData kd(robot);
  const Vec6 G = robot.gravity_wrench(Mat3::Identity());
  for (const auto& p : v) {
    ASSERT_TRUE(p.is_array() && p.size() == 3);
    Pose x;
    for (int k = 0; k < 3; ++k) {
      x.p_world[k] = p[static_cast<std::size_t>(k)].get<double>();
      // Inside the default extent, 0.8 of the frame half sizes.
      EXPECT_LE(std::abs(x.p_world[k]), 0.8 * robot.params().frame_half_extent_m[k] + 1e-4);
    }
    inverse_kinematics(robot, x, kd);
    const Mat6M W = structure_matrix(kd);
    // Gravity plus every vertex of the box is held within the bounds.
    for (int vtx = 0; vtx < 64; ++vtx) {
      Vec6 F = G;
      for (int k = 0; k < 6; ++k) F[k] += ((vtx >> k) & 1 ? 1.0 : -1.0) * (k < 3 ? 5.0 : 0.5);
      EXPECT_GT(tension_slack(W, F, robot.tension_bounds()), 0.0) << p.dump() << " vertex " << vtx;
    }
  }
}

}  // namespace
}  // namespace cdpr::study
