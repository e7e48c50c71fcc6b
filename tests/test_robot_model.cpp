// The robot loader: the shipped default file equals the robot of docs/MODEL.md §Default robot
// built in code, and every kind of bad input is rejected with a ConfigError that names the file,
// the field and what was expected ("robot.json: cable 4 (cables[3].frame_anchor_m): expected 3
// numbers, got 2").
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "cdpr/io/json_view.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/model/robot_model.hpp"

namespace cdpr {
namespace {

const std::string kDefaultRobotFile =
    std::string(CDPR_SOURCE_DIR) + "/studies/robots/kntu_cdrpm.json";

nlohmann::json default_robot_json() {
  std::ifstream in(kDefaultRobotFile);
  return nlohmann::json::parse(in);
}

// A per-test file name, so that the message can be checked to name it.
std::string temp_path(const std::string& stem) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return ::testing::TempDir() + "cdpr_" + info->name() + "_" + stem;
}

std::string write_file(const std::string& stem, const std::string& text) {
  const std::string path = temp_path(stem);
  std::ofstream(path) << text;
  return path;
}

std::string write_json(const nlohmann::json& j) { return write_file("robot.json", j.dump(2)); }

// Runs `f`, which must throw ConfigError, and checks that the message contains every part.
void expect_config_error(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no ConfigError thrown";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    for (const auto& part : parts)
      EXPECT_NE(msg.find(part), std::string::npos)
          << "message \"" << msg << "\" lacks \"" << part << "\"";
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected ConfigError, got another exception: " << e.what();
  }
}

// Loads the default document after `edit` from a file and expects a ConfigError naming the file
// and containing `parts` (the field path and the expectation).
void expect_load_error(const std::function<void(nlohmann::json&)>& edit,
                       std::vector<std::string> parts) {
  nlohmann::json j = default_robot_json();
  edit(j);
  const std::string path = write_json(j);
  parts.insert(parts.begin(), path + ": ");
  expect_config_error([&] { load_robot(path); }, parts);
}

void expect_params_error(const std::function<void(RobotParams&)>& edit,
                         const std::vector<std::string>& parts) {
  RobotParams p = default_robot_params();
  edit(p);
  std::vector<std::string> all{"params.json: "};
  all.insert(all.end(), parts.begin(), parts.end());
  expect_config_error([&] { RobotModel(p, "params.json"); }, all);
}

void expect_same_params(const RobotParams& a, const RobotParams& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.frame_half_extent_m, b.frame_half_extent_m);
  EXPECT_EQ(a.platform_half_size_m, b.platform_half_size_m);
  EXPECT_EQ(a.mass_kg, b.mass_kg);
  EXPECT_EQ(a.inertia_kg_m2, b.inertia_kg_m2);
  EXPECT_EQ(a.com_platform_m, b.com_platform_m);
  EXPECT_EQ(a.cable_density_kg_per_m, b.cable_density_kg_per_m);
  EXPECT_EQ(a.t_min_N, b.t_min_N);
  EXPECT_EQ(a.t_max_N, b.t_max_N);
  EXPECT_EQ(a.length_min_m, b.length_min_m);
  EXPECT_EQ(a.length_max_m, b.length_max_m);
  EXPECT_EQ(a.cable_diameter_m, b.cable_diameter_m);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.gravity_m_s2, b.gravity_m_s2);
  ASSERT_EQ(a.cable_limits.size(), b.cable_limits.size());
  for (std::size_t i = 0; i < a.cable_limits.size(); ++i) {
    const CableLimits &x = a.cable_limits[i], &y = b.cable_limits[i];
    EXPECT_EQ(x.t_min_N, y.t_min_N) << "cable " << i;
    EXPECT_EQ(x.t_max_N, y.t_max_N) << "cable " << i;
    EXPECT_EQ(x.length_min_m, y.length_min_m) << "cable " << i;
    EXPECT_EQ(x.length_max_m, y.length_max_m) << "cable " << i;
    EXPECT_EQ(x.diameter_m, y.diameter_m) << "cable " << i;
  }
  ASSERT_EQ(a.frame_anchors_m.size(), b.frame_anchors_m.size());
  ASSERT_EQ(a.platform_anchors_m.size(), b.platform_anchors_m.size());
  for (std::size_t i = 0; i < a.frame_anchors_m.size(); ++i) {
    EXPECT_EQ(a.frame_anchors_m[i], b.frame_anchors_m[i]) << "cable " << i;
    EXPECT_EQ(a.platform_anchors_m[i], b.platform_anchors_m[i]) << "cable " << i;
  }
}

// ---- the shipped robot -----------------------------------------------------------------------

// Exact equality: the file's decimals and the code's literals round to the same doubles.
TEST(RobotModel, ShippedFileEqualsDefaultParams) {
  const RobotModel loaded = load_robot(kDefaultRobotFile);
  expect_same_params(loaded.params(), default_robot_params());
  EXPECT_EQ(loaded.num_cables(), 8);
}

// The table of docs/MODEL.md §Default robot, stated independently of default_robot_params().
TEST(RobotModel, ShippedFileMatchesDesignTable) {
  const RobotModel r = load_robot(kDefaultRobotFile);
  EXPECT_EQ(r.params().frame_half_extent_m, Vec3(1.0, 2.0, 0.5));
  EXPECT_EQ(r.params().platform_half_size_m, 0.1);
  EXPECT_EQ(r.mass_kg(), 5.0);
  EXPECT_EQ(r.inertia_kg_m2(), 0.033 * Mat3::Identity());
  EXPECT_EQ(r.cable_density_kg_per_m(), 0.007);
  EXPECT_EQ(r.t_min_N(), VecM::Constant(8, 10.0));
  EXPECT_EQ(r.t_max_N(), VecM::Constant(8, 500.0));
  // Cable i joins the frame corner and the platform corner of the same sign pattern.
  for (int i = 0; i < r.num_cables(); ++i) {
    const Vec3 a = r.frame_anchors().col(i), b = r.platform_anchors().col(i);
    EXPECT_EQ(a.cwiseAbs(), Vec3(1.0, 2.0, 0.5)) << i;
    EXPECT_EQ(b.cwiseAbs(), Vec3(0.1, 0.1, 0.1)) << i;
    EXPECT_EQ(a.cwiseSign(), b.cwiseSign()) << i;
  }
  // Gravity wrench [0, 0, m g, 0, 0, 0] (docs/MODEL.md §Conventions, G-hat).
  Vec6 G = Vec6::Zero();
  G[2] = 5.0 * kGravity_m_s2;
  EXPECT_EQ(r.gravity_wrench(Mat3::Identity()), G);
}

TEST(RobotModel, JsonRoundTripPreservesParams) {
  const RobotModel r(default_robot_params());
  expect_same_params(robot_from_json(robot_to_json(r), "round trip").params(), r.params());
}

// ---- shared anchors, per-cable limits ------------------------------------------------------

// The default robot with per-cable fields on cables 1 and 6 and robot-wide length and diameter
// defaults.
nlohmann::json robot_with_cable_limits() {
  nlohmann::json j = default_robot_json();
  j["length_m"] = {{"min", 0.5}, {"max", 4.0}};
  j["cable_diameter_m"] = 0.003;
  j["cables"][1]["tension_N"] = {{"min", 20.0}, {"max", 300.0}};
  j["cables"][1]["diameter_m"] = 0.004;
  j["cables"][6]["tension_N"] = {{"max", 250.0}};  // min: the robot's 10 N
  j["cables"][6]["length_m"] = {{"min", 1.0}};     // max: the robot's 4 m
  return j;
}

TEST(RobotModel, PerCableLimitsOverrideTheDefaults) {
  const RobotModel r = robot_from_json(robot_with_cable_limits(), "limits.json");
  for (int i = 0; i < 8; ++i) {
    const bool c1 = i == 1, c6 = i == 6;
    EXPECT_EQ(r.t_min_N()[i], c1 ? 20.0 : 10.0) << i;
    EXPECT_EQ(r.t_max_N()[i], c1 ? 300.0 : c6 ? 250.0 : 500.0) << i;
    EXPECT_EQ(r.length_min_m()[i], c6 ? 1.0 : 0.5) << i;
    EXPECT_EQ(r.length_max_m()[i], 4.0) << i;
    EXPECT_EQ(r.cable_diameter_m()[i], c1 ? 0.004 : 0.003) << i;
  }
  EXPECT_EQ(r.tension_bounds().lo, r.t_min_N());
  EXPECT_EQ(r.tension_bounds().hi, r.t_max_N());
}

TEST(RobotModel, WithoutPerCableFieldsEveryCableTakesTheDefaults) {
  const RobotModel r = load_robot(kDefaultRobotFile);
  EXPECT_TRUE(r.params().cable_limits.empty());
  EXPECT_EQ(r.length_min_m(), VecM::Zero(8));
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(std::isinf(r.length_max_m()[i])) << i;
  EXPECT_EQ(r.cable_diameter_m(), VecM::Constant(8, RobotParams().cable_diameter_m));
}

TEST(RobotModel, JsonRoundTripPreservesPerCableLimits) {
  nlohmann::json j = robot_with_cable_limits();
  j["source"] = "a test";
  const RobotModel r = robot_from_json(j, "limits.json");
  const nlohmann::json back = robot_to_json(r);
  expect_same_params(robot_from_json(back, "round trip").params(), r.params());
  // Only the given fields are written back: cable 6 has no diameter, cable 0 no fields at all.
  EXPECT_FALSE(back["cables"][6].contains("diameter_m"));
  EXPECT_FALSE(back["cables"][6]["tension_N"].contains("min"));
  EXPECT_EQ(back["cables"][0].size(), 2u);
}

// IPAnema 1's pattern: two cables on each platform anchor (cables i and i + 4), and a frame
// anchor feeding two cables. Loads, and W keeps rank 6.
TEST(RobotModel, SharedAnchorsAreAllowed) {
  nlohmann::json j = default_robot_json();
  for (int i = 4; i < 8; ++i)
    j["cables"][i]["platform_anchor_m"] = j["cables"][i - 4]["platform_anchor_m"];
  const RobotModel r = robot_from_json(j, "shared.json");
  for (int i = 4; i < 8; ++i)
    EXPECT_EQ(r.platform_anchors().col(i), r.platform_anchors().col(i - 4));
  nlohmann::json k = default_robot_json();
  k["cables"][5]["frame_anchor_m"] = k["cables"][2]["frame_anchor_m"];
  EXPECT_NO_THROW(robot_from_json(k, "shared_frame.json"));
}

// m from 7 to 12 loads (extra cables: copies of existing ones moved along the frame's x edge).
TEST(RobotModel, SevenToTwelveCablesLoad) {
  for (int m = 7; m <= 12; ++m) {
    nlohmann::json j = default_robot_json();
    while (static_cast<int>(j["cables"].size()) > m) j["cables"].erase(j["cables"].size() - 1);
    for (int i = 8; i < m; ++i) {
      nlohmann::json c = j["cables"][i - 8];
      c["frame_anchor_m"][0] = 0.5;
      j["cables"].push_back(c);
    }
    const RobotModel r = robot_from_json(j, "m.json");
    EXPECT_EQ(r.num_cables(), m);
    EXPECT_EQ(r.t_min_N().size(), m);
  }
}

TEST(RobotModelErrors, PerCableTensionMinAboveMax) {
  expect_load_error(
      [](nlohmann::json& j) {
        j["cables"][2]["tension_N"] = {{"min", 400.0}, {"max", 300.0}};
      },
      {"cable 3 (cables[2].tension_N): ", "expected min < max", "min 400", "max 300"});
  // Against the robot-wide default: max 5 N below the robot's 10 N minimum.
  expect_load_error(
      [](nlohmann::json& j) {
        j["cables"][4]["tension_N"] = {{"max", 5.0}};
      },
      {"cable 5 (cables[4].tension_N): ", "expected min < max", "min 10", "max 5"});
  expect_load_error(
      [](nlohmann::json& j) {
        j["cables"][0]["tension_N"] = {{"min", -1.0}};
      },
      {"cable 1 (cables[0].tension_N.min): ", "expected a finite tension >= 0 N, got -1"});
  expect_load_error(
      [](nlohmann::json& j) {
        j["cables"][0]["tension_N"] = {{"mid", 1.0}};
      },
      {"cables[0].tension_N", "mid"});
}

TEST(RobotModelErrors, LengthMinAboveMax) {
  expect_load_error(
      [](nlohmann::json& j) {
        j["cables"][3]["length_m"] = {{"min", 3.0}, {"max", 2.0}};
      },
      {"cable 4 (cables[3].length_m): ", "expected min < max", "min 3", "max 2"});
  expect_load_error(
      [](nlohmann::json& j) {
        j["length_m"] = {{"min", 3.0}, {"max", 2.0}};
      },
      {"length_m: ", "expected min < max", "min 3", "max 2"});
  expect_load_error(
      [](nlohmann::json& j) {
        j["length_m"] = {{"min", -0.1}};
      },
      {"length_m.min: ", "expected a finite length >= 0 m, got -0.1"});
  expect_load_error(
      [](nlohmann::json& j) {
        j["cables"][7]["length_m"] = {{"min", -2.0}};
      },
      {"cable 8 (cables[7].length_m.min): ", "expected a finite length >= 0 m, got -2"});
}

TEST(RobotModelErrors, NonPositiveDiameter) {
  expect_load_error([](nlohmann::json& j) { j["cable_diameter_m"] = 0.0; },
                    {"cable_diameter_m: ", "expected a finite diameter > 0 m, got 0"});
  expect_load_error(
      [](nlohmann::json& j) { j["cables"][1]["diameter_m"] = -0.002; },
      {"cable 2 (cables[1].diameter_m): ", "expected a finite diameter > 0 m, got -0.002"});
}

TEST(RobotModelErrors, PerCableLimitsForSomeCablesOnlyInParams) {
  expect_params_error([](RobotParams& p) { p.cable_limits.resize(3); },
                      {"cables: ", "expected per-cable limits for none or all 8 cables, got 3"});
}

// ---- bad files -------------------------------------------------------------------------------

TEST(RobotModelErrors, FileDoesNotExist) {
  const std::string path = temp_path("no_such_robot.json");
  expect_config_error([&] { load_robot(path); }, {path + ": ", "cannot open file"});
}

TEST(RobotModelErrors, InvalidJson) {
  const std::string path = write_file("robot.json", "{\"name\": \"x\",\n \"frame\": {\n");
  expect_config_error([&] { load_robot(path); }, {path + ": ", "invalid JSON"});
}

// nlohmann 3.11 reports a number too large for a double (1e999) as out_of_range.406, not as a
// parse_error, and read_json_file catches only parse_error, so the exception escapes untranslated
// without the file name. DISABLED until read_json_file catches nlohmann::json::exception (the
// base of both); see the report of this test's author.
TEST(RobotModelErrors, NumberOverflowInFile) {
  const std::string text = default_robot_json().dump(2);
  const std::string key = "\"mass_kg\": 5.0";
  const auto at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  const std::string path = write_file(
      "robot.json", text.substr(0, at) + "\"mass_kg\": 1e999" + text.substr(at + key.size()));
  expect_config_error([&] { load_robot(path); }, {path + ": ", "1e999"});
}

// A directory opens as an ifstream on Linux and fails on the first read with
// std::ios_base::failure, which read_json_file does not translate. DISABLED until it checks for a
// regular file (or catches std::exception around the parse); see the report.
TEST(RobotModelErrors, PathIsADirectory) {
  const std::string path = ::testing::TempDir();
  expect_config_error([&] { load_robot(path); }, {path + ": "});
}

// A positive-number field must echo the offending value readably; positive() formats it with
// std::to_string, which prints -1e-07 as "-0.000000". DISABLED until it uses %g formatting.
TEST(RobotModelErrors, NonPositiveValueIsEchoedReadably) {
  expect_load_error([](nlohmann::json& j) { j["platform"]["half_size_m"] = -1e-7; },
                    {"platform.half_size_m: ", "expected a positive number, got -1e-07"});
}

TEST(RobotModelErrors, MissingField) {
  expect_load_error([](nlohmann::json& j) { j["platform"].erase("mass_kg"); },
                    {"platform.mass_kg: ", "missing required field"});
  expect_load_error([](nlohmann::json& j) { j.erase("cables"); },
                    {"cables: ", "missing required field"});
}

TEST(RobotModelErrors, UnknownField) {
  // A misspelt optional field must not be silently ignored (it would fall back to a default).
  expect_load_error(
      [](nlohmann::json& j) {
        j["platform"]["com"] = {0, 0, 0};
      },
      {"platform.com: ", "unknown field", "com_m"});
  expect_load_error(
      [](nlohmann::json& j) {
        j["gravity"] = {0, 0, -9.81};
      },
      {"gravity: ", "unknown field", "gravity_m_s2"});
  expect_load_error(
      [](nlohmann::json& j) {
        j["cables"][2]["anchor"] = {0, 0, 0};
      },
      {"cable 3 (cables[2].anchor): ", "unknown field", "frame_anchor_m"});
}

TEST(RobotModelErrors, WrongVectorSize) {
  expect_load_error(
      [](nlohmann::json& j) {
        j["cables"][3]["frame_anchor_m"] = {1.0, 2.0};
      },
      {"cable 4 (cables[3].frame_anchor_m): expected 3 numbers, got 2"});
  expect_load_error(
      [](nlohmann::json& j) {
        j["gravity_m_s2"] = {0.0, 0.0, -9.81, 0.0};
      },
      {"gravity_m_s2: expected 3 numbers, got 4"});
}

TEST(RobotModelErrors, WrongType) {
  expect_load_error([](nlohmann::json& j) { j["platform"]["mass_kg"] = "5"; },
                    {"platform.mass_kg: ", "expected a number, got a string"});
}

// JSON has no literal for NaN or infinity, so a non-finite number reaches the loader only from a
// document built in code, or from RobotParams.
TEST(RobotModelErrors, NonFiniteNumber) {
  nlohmann::json j = default_robot_json();
  j["platform"]["mass_kg"] = std::numeric_limits<double>::quiet_NaN();
  expect_config_error([&] { robot_from_json(j, "doc.json"); },
                      {"doc.json: ", "platform.mass_kg: ", "expected a finite number"});
  j = default_robot_json();
  j["cables"][1]["platform_anchor_m"][2] = std::numeric_limits<double>::infinity();
  expect_config_error(
      [&] { robot_from_json(j, "doc.json"); },
      {"doc.json: ", "cable 2 (cables[1].platform_anchor_m[2]): ", "expected a finite number"});

  expect_params_error([](RobotParams& p) { p.mass_kg = std::numeric_limits<double>::quiet_NaN(); },
                      {"platform.mass_kg: ", "expected a finite number"});
  expect_params_error(
      [](RobotParams& p) { p.frame_anchors_m[4].y() = std::numeric_limits<double>::infinity(); },
      {"cable 5 (cables[4].frame_anchor_m): ", "expected finite numbers"});
  expect_params_error(
      [](RobotParams& p) { p.inertia_kg_m2(1, 2) = std::numeric_limits<double>::quiet_NaN(); },
      {"platform.inertia_kg_m2: ", "expected finite numbers"});
}

TEST(RobotModelErrors, NonPositiveMass) {
  expect_load_error([](nlohmann::json& j) { j["platform"]["mass_kg"] = 0.0; },
                    {"platform.mass_kg: ", "expected a positive mass, got 0"});
  expect_load_error([](nlohmann::json& j) { j["platform"]["mass_kg"] = -5.0; },
                    {"platform.mass_kg: ", "expected a positive mass, got -5"});
}

TEST(RobotModelErrors, InertiaNotSymmetric) {
  expect_load_error(
      [](nlohmann::json& j) {
        j["platform"]["inertia_kg_m2"] = {
            {0.033, 0.001, 0.0}, {0.0, 0.033, 0.0}, {0.0, 0.0, 0.033}};
      },
      {"platform.inertia_kg_m2: ", "expected a symmetric matrix"});
}

TEST(RobotModelErrors, InertiaNotPositiveDefinite) {
  // Principal form: eigenvalues are the diagonal, the smallest is -0.01.
  expect_load_error(
      [](nlohmann::json& j) {
        j["platform"]["inertia_kg_m2"] = {0.033, 0.033, -0.01};
      },
      {"platform.inertia_kg_m2: ", "expected a positive definite matrix",
       "smallest eigenvalue is -0.01"});
  // Symmetric with positive diagonal but indefinite: [[1, 2], [2, 1]] has eigenvalues 3 and -1.
  expect_load_error(
      [](nlohmann::json& j) {
        j["platform"]["inertia_kg_m2"] = {{1.0, 2.0, 0.0}, {2.0, 1.0, 0.0}, {0.0, 0.0, 1.0}};
      },
      {"platform.inertia_kg_m2: ", "expected a positive definite matrix",
       "smallest eigenvalue is -1"});
}

TEST(RobotModelErrors, InertiaViolatesTriangleInequality) {
  // Positive definite, but 0.01 + 0.01 < 0.1: no rigid body has these principal moments.
  expect_load_error(
      [](nlohmann::json& j) {
        j["platform"]["inertia_kg_m2"] = {0.01, 0.01, 0.1};
      },
      {"platform.inertia_kg_m2: ", "triangle inequality"});
}

TEST(RobotModelErrors, NegativeMinimumTension) {
  expect_load_error([](nlohmann::json& j) { j["tension_N"]["min"] = -1.0; },
                    {"tension_N.min: ", "expected a tension >= 0 N, got -1"});
}

TEST(RobotModelErrors, MinimumTensionNotBelowMaximum) {
  expect_load_error(
      [](nlohmann::json& j) {
        j["tension_N"]["min"] = 100.0;
        j["tension_N"]["max"] = 100.0;
      },
      {"tension_N: ", "expected min < max", "min 100", "max 100"});
  expect_load_error(
      [](nlohmann::json& j) {
        j["tension_N"]["min"] = 600.0;
        j["tension_N"]["max"] = 500.0;
      },
      {"tension_N: ", "expected min < max", "min 600", "max 500"});
}

TEST(RobotModelErrors, FewerThanSevenCables) {
  // A 6-DOF platform needs m >= 7 cables for all tensions to be positive (m = n + 1).
  expect_load_error(
      [](nlohmann::json& j) {
        j["cables"].erase(7);
        j["cables"].erase(6);
      },
      {"cables: ", "expected at least 7 cables", "got 6"});
}

// Two cables with both anchors equal are one cable listed twice: refused, naming both.
TEST(RobotModelErrors, DuplicateCable) {
  expect_load_error(
      [](nlohmann::json& j) {
        j["cables"][5]["frame_anchor_m"] = j["cables"][2]["frame_anchor_m"];
        j["cables"][5]["platform_anchor_m"] = j["cables"][2]["platform_anchor_m"];
      },
      {"cable 6 (cables[5]): ", "duplicates cable 3 (cables[2])",
       "the same frame_anchor_m and platform_anchor_m"});
}

TEST(RobotModelErrors, ZeroCableLengthAtHome) {
  expect_load_error(
      [](nlohmann::json& j) {
        j["cables"][3]["platform_anchor_m"] = j["cables"][3]["frame_anchor_m"];
      },
      {"cable 4 (cables[3]): ", "zero cable length"});
}

// Distinct anchors, yet every cable line passes through G at the home pose: with
// b_i = 0.1 a_i / |a_i| the cable direction s_i is parallel to b_i, so every moment row
// E_i x s_i = b_i x s_i vanishes and J = [s_i^T, 0] has rank 3. The cables can then exert no
// moment about G at home.
TEST(RobotModelErrors, RankDeficientLayoutAtHome) {
  expect_load_error(
      [](nlohmann::json& j) {
        for (auto& c : j["cables"]) {
          const Vec3 a(c["frame_anchor_m"][0].get<double>(), c["frame_anchor_m"][1].get<double>(),
                       c["frame_anchor_m"][2].get<double>());
          const Vec3 b = 0.1 * a.normalized();
          c["platform_anchor_m"] = {b.x(), b.y(), b.z()};
        }
      },
      {"cables: ", "rank-deficient at the home pose",
       "the cables cannot resist rotation about x, rotation about y or rotation about z"});
}

TEST(RobotModelErrors, NegativeCableDensity) {
  expect_load_error([](nlohmann::json& j) { j["cable_density_kg_per_m"] = -0.007; },
                    {"cable_density_kg_per_m: ", "expected a finite number >= 0, got -0.007"});
}

TEST(RobotModelErrors, NonPositiveFrameSize) {
  expect_load_error([](nlohmann::json& j) { j["frame"]["half_width_m"] = 0.0; },
                    {"frame.half_width_m: ", "expected a positive number"});
}

}  // namespace
}  // namespace cdpr
