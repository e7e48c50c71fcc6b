// The controller's model mismatch (perturb_params, cdpr/sim/scenario.hpp, and the scenario's
// controller.model): scales are applied exactly and only to their parameter; anchor errors are
// zero-mean Gaussian offsets of the frame anchors with the requested standard deviation,
// reproducible from their seed, the platform anchors untouched; all scales 1 and no anchor
// error is the identity (the controller shares the plant's robot).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cdpr/io/robot_json.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/sim/scenario.hpp"

namespace cdpr {
namespace {

nlohmann::json scenario_json(const nlohmann::json& model) {
  nlohmann::json j;
  j["robot"] = robot_to_json(RobotModel(default_robot_params()));
  j["controller"] = {{"type", "idc"}};
  if (!model.is_null()) j["controller"]["model"] = model;
  return j;
}

TEST(ControllerModel, ScalesAreAppliedExactly) {
  const RobotParams truth = default_robot_params();
  const RobotParams p = perturb_params(truth, 1.1, 0.8, 2.5, 0.0, 1);
  EXPECT_EQ(p.mass_kg, truth.mass_kg * 1.1);
  EXPECT_EQ(p.inertia_kg_m2, truth.inertia_kg_m2 * 0.8);
  EXPECT_EQ(p.cable_density_kg_per_m, truth.cable_density_kg_per_m * 2.5);
  // Nothing else changes.
  EXPECT_EQ(p.com_platform_m, truth.com_platform_m);
  EXPECT_EQ(p.gravity_m_s2, truth.gravity_m_s2);
  EXPECT_EQ(p.t_min_N, truth.t_min_N);
  EXPECT_EQ(p.t_max_N, truth.t_max_N);
  ASSERT_EQ(p.frame_anchors_m.size(), truth.frame_anchors_m.size());
  for (std::size_t i = 0; i < p.frame_anchors_m.size(); ++i) {
    EXPECT_EQ(p.frame_anchors_m[i], truth.frame_anchors_m[i]);  // anchor_error_m = 0
    EXPECT_EQ(p.platform_anchors_m[i], truth.platform_anchors_m[i]);
  }
}

TEST(ControllerModel, AnchorErrorHasTheRequestedStandardDeviation) {
  // 400 seeds x 8 anchors x 3 axes = 9600 draws of N(0, sigma^2): the sample standard deviation
  // has a relative standard error of 1 / sqrt(2 N) = 0.7 %, the mean one of sigma / sqrt(N) =
  // 1 % of sigma; the tolerances (4 % and 5 %) are more than 5 standard errors.
  const RobotParams truth = default_robot_params();
  const double sigma = 2e-3;
  double sum = 0.0, sq = 0.0;
  Vec3 sq_axis = Vec3::Zero();
  double n = 0;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    const RobotParams p = perturb_params(truth, 1.0, 1.0, 1.0, sigma, seed);
    for (std::size_t i = 0; i < p.frame_anchors_m.size(); ++i) {
      const Vec3 d = p.frame_anchors_m[i] - truth.frame_anchors_m[i];
      sum += d.sum();
      sq += d.squaredNorm();
      sq_axis += d.cwiseProduct(d);
      n += 3.0;
      EXPECT_EQ(p.platform_anchors_m[i], truth.platform_anchors_m[i]);
    }
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sq / n - mean * mean);
  EXPECT_NEAR(sd / sigma, 1.0, 0.04);
  EXPECT_LT(std::abs(mean) / sigma, 0.05);
  for (int k = 0; k < 3; ++k)  // each axis alone: N / 3 draws, relative error 1.2 %
    EXPECT_NEAR(std::sqrt(sq_axis[k] / (n / 3.0)) / sigma, 1.0, 0.07) << "axis " << k;
}

TEST(ControllerModel, AnchorErrorIsReproducibleFromItsSeed) {
  const RobotParams truth = default_robot_params();
  const RobotParams a = perturb_params(truth, 1.0, 1.0, 1.0, 1e-3, 17);
  const RobotParams b = perturb_params(truth, 1.0, 1.0, 1.0, 1e-3, 17);
  const RobotParams c = perturb_params(truth, 1.0, 1.0, 1.0, 1e-3, 18);
  bool differs = false;
  for (std::size_t i = 0; i < a.frame_anchors_m.size(); ++i) {
    EXPECT_EQ(a.frame_anchors_m[i], b.frame_anchors_m[i]);
    differs |= (a.frame_anchors_m[i] - c.frame_anchors_m[i]).norm() > 1e-9;
  }
  EXPECT_TRUE(differs);
  // The offsets are sigma times a fixed draw: doubling sigma doubles every offset.
  const RobotParams d = perturb_params(truth, 1.0, 1.0, 1.0, 2e-3, 17);
  for (std::size_t i = 0; i < a.frame_anchors_m.size(); ++i)
    EXPECT_LT(((d.frame_anchors_m[i] - truth.frame_anchors_m[i]) -
               2.0 * (a.frame_anchors_m[i] - truth.frame_anchors_m[i]))
                  .norm(),
              1e-15);
}

TEST(ControllerModel, ScenarioJsonAppliesTheModelMismatch) {
  const nlohmann::json model = {{"mass_scale", 1.2},
                                {"inertia_scale", 0.5},
                                {"cable_density_scale", 3.0},
                                {"anchor_error_m", 1e-3},
                                {"anchor_seed", 5}};
  const Scenario sc = scenario_from_json(scenario_json(model), "test", ".");
  ASSERT_NE(sc.controller_robot, sc.plant_robot);
  const RobotParams& truth = sc.plant_robot->params();
  const RobotParams expect = perturb_params(truth, 1.2, 0.5, 3.0, 1e-3, 5);
  const RobotParams& got = sc.controller_robot->params();
  EXPECT_EQ(got.mass_kg, truth.mass_kg * 1.2);
  EXPECT_EQ(got.inertia_kg_m2, truth.inertia_kg_m2 * 0.5);
  EXPECT_EQ(got.cable_density_kg_per_m, truth.cable_density_kg_per_m * 3.0);
  for (std::size_t i = 0; i < got.frame_anchors_m.size(); ++i) {
    EXPECT_EQ(got.frame_anchors_m[i], expect.frame_anchors_m[i]);
    EXPECT_GT((got.frame_anchors_m[i] - truth.frame_anchors_m[i]).norm(), 0.0);
    EXPECT_EQ(got.platform_anchors_m[i], truth.platform_anchors_m[i]);
  }
  // The plant keeps the true parameters.
  const RobotParams dflt = default_robot_params();
  EXPECT_EQ(truth.mass_kg, dflt.mass_kg);
  for (std::size_t i = 0; i < truth.frame_anchors_m.size(); ++i)
    EXPECT_EQ(truth.frame_anchors_m[i], dflt.frame_anchors_m[i]);
}

TEST(ControllerModel, NoMismatchIsTheIdentity) {
  const Scenario a = scenario_from_json(scenario_json(nullptr), "test", ".");
  EXPECT_EQ(a.controller_robot, a.plant_robot);
  const nlohmann::json ones = {{"mass_scale", 1},
                               {"inertia_scale", 1},
                               {"cable_density_scale", 1},
                               {"anchor_error_m", 0},
                               {"anchor_seed", 3}};
  const Scenario b = scenario_from_json(scenario_json(ones), "test", ".");
  EXPECT_EQ(b.controller_robot, b.plant_robot);
  // perturb_params with unit scales reproduces every number.
  const RobotParams truth = default_robot_params();
  const RobotParams p = perturb_params(truth, 1.0, 1.0, 1.0, 0.0, 99);
  EXPECT_EQ(p.mass_kg, truth.mass_kg);
  EXPECT_EQ(p.inertia_kg_m2, truth.inertia_kg_m2);
  EXPECT_EQ(p.cable_density_kg_per_m, truth.cable_density_kg_per_m);
}

TEST(ControllerModel, BadScalesAreRejected) {
  for (const auto& [field, value] :
       std::vector<std::pair<std::string, double>>{{"mass_scale", 0.0},
                                                   {"inertia_scale", -1.0},
                                                   {"cable_density_scale", -0.5},
                                                   {"anchor_error_m", -1e-3}}) {
    try {
      scenario_from_json(scenario_json({{field, value}}), "test", ".");
      ADD_FAILURE() << field << " = " << value << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace cdpr
