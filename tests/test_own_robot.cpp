// End to end on robots the repository does not ship: a robot written here (a 4 x 4 x 3 m frame,
// a 10 kg cube of 0.3 m, eight cables in the KNTU robot's layout, scaled) goes through `cdpr
// setup`, `cdpr check`, a four-controller `cdpr study` and plots/paper_figures.py; and every
// CASPR import of studies/robots/caspr/ gets a scenario from `cdpr setup` that passes `cdpr
// check` and simulates 0.5 s without diverging.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.hpp"

namespace cdpr {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::read_file;
using test::run_cdpr;

// The KNTU robot's file (studies/robots/kntu_cdrpm.json) scaled to frame half sizes (2, 2, 1.5) m,
// in its cable order, but crossed: cable i from the frame corner (sx, sy, sz) to the platform
// corner (-sx, sy, sz), so that the two cables of each frame edge along x cross. (The KNTU
// file's uncrossed layout, each cable to the platform corner of the same signs, resists no
// rotation about z on a square frame: `cdpr setup` refuses it, the Jacobian rank-deficient.) cube
// of half size 0.15 m, 10 kg, inertia m (2a)^2 / 6 = 0.15 kg m^2; tensions 10 to 1000 N (the KNTU
// robot's 10 to 500 N for 5 kg, the upper bound doubled with the weight).
json own_robot() {
  json cables = json::array();
  for (int sz : {-1, 1})
    for (int sy : {-1, 1})
      for (int sx : {-1, 1})
        cables.push_back({{"frame_anchor_m", {2.0 * sx, 2.0 * sy, 1.5 * sz}},
                          {"platform_anchor_m", {-0.15 * sx, 0.15 * sy, 0.15 * sz}}});
  return {{"name", "own test robot (4 x 4 x 3 m, 10 kg cube)"},
          {"frame", {{"half_length_m", 2.0}, {"half_width_m", 2.0}, {"half_height_m", 1.5}}},
          {"platform",
           {{"half_size_m", 0.15},
            {"mass_kg", 10.0},
            {"inertia_kg_m2", {{0.15, 0, 0}, {0, 0.15, 0}, {0, 0, 0.15}}},
            {"com_m", {0, 0, 0}}}},
          {"cable_density_kg_per_m", 0.007},
          {"tension_N", {{"min", 10.0}, {"max", 1000.0}}},
          {"gravity_m_s2", {0, 0, -9.81}},
          {"cables", cables}};
}

// The rows of a CSV file as column -> value maps.
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p) {
  std::istringstream in(read_file(p));
  std::string line;
  std::vector<std::string> head;
  std::vector<std::map<std::string, std::string>> rows;
  auto split = [](const std::string& s) {
    std::vector<std::string> f;
    std::stringstream ss(s);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    if (!s.empty() && s.back() == ',') f.emplace_back();
    return f;
  };
  if (std::getline(in, line)) head = split(line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto f = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < head.size() && i < f.size(); ++i) row[head[i]] = f[i];
    rows.push_back(row);
  }
  return rows;
}

class OwnRobotTest : public test::TempDirTest {
 protected:
  OwnRobotTest() : TempDirTest("own_robot_") {}
};

TEST_F(OwnRobotTest, SetupCheckStudyAndFigures) {
  const std::string robot_text = own_robot().dump(2) + "\n";
  std::ofstream(dir_ / "robot.json") << robot_text;

  auto r = run_cdpr("setup robot.json --out scenario.json", dir_);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  r = run_cdpr("check scenario.json", dir_);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("clean"), std::string::npos) << r.out;

  // The four controllers on the setup scenario as written (the whole helix, about 7.4 s of
  // simulated time: about 11 s of the test on two loaded cores).
  const json base = json::parse(read_file(dir_ / "scenario.json"));
  const json spec = {
      {"name", "own_robot"},
      {"base", base},
      {"axes",
       {{{"path", "controller.type"}, {"values", {"joint", "workspace", "idc", "integrated"}}}}},
      {"logs", {{"controllers", {"integrated"}}, {"max_runs", 1}}}};
  std::ofstream(dir_ / "spec.json") << spec.dump(2);
  r = run_cdpr("study spec.json --out out", dir_);
  ASSERT_EQ(r.code, 0) << r.out << r.err;

  const auto runs = read_csv(dir_ / "out/runs.csv");
  ASSERT_EQ(runs.size(), 4u);
  for (const auto& row : runs) {
    ASSERT_TRUE(row.count("status")) << "runs.csv has no status column";
    EXPECT_EQ(row.at("status"), "ok") << "controller " << row.at("controller");
  }

  const std::string py = "/usr/bin/python3 '" + std::string(CDPR_SOURCE_DIR) +
                         "/plots/paper_figures.py' '" + (dir_ / "out").string() + "' >'" +
                         (dir_ / "py.txt").string() + "' 2>&1";
  ASSERT_EQ(std::system(py.c_str()), 0) << read_file(dir_ / "py.txt");
  for (const char* f : {"fig4_path", "fig5_errors", "fig6_tensions", "fig7_norms"})
    for (const char* ext : {".png", ".svg"})
      EXPECT_TRUE(fs::exists(dir_ / "out" / (std::string(f) + ext))) << f << ext;

  // The study's own copy of the robot, the one the figures draw, is this robot.
  const json in_base = json::parse(read_file(dir_ / "out/inputs/base.json"));
  ASSERT_TRUE(in_base.at("robot").is_string()) << in_base.at("robot");
  const fs::path copy = dir_ / "out/inputs" / in_base.at("robot").get<std::string>();
  ASSERT_TRUE(fs::exists(copy)) << copy;
  EXPECT_EQ(read_file(copy), robot_text) << copy;
}

// The CASPR imports `cdpr setup` cannot give a working scenario, each with the reason (a
// limitation of the robot, not of the tools): a fix shows as an unexpected pass.
const std::map<std::string, std::string> kCasprKnownFailures = {};

std::vector<std::string> caspr_robots() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(fs::path(CDPR_SOURCE_DIR) / "studies/robots/caspr"))
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

class CasprSetupTest : public ::testing::TestWithParam<std::string> {};

TEST_P(CasprSetupTest, SetupChecksAndSimulates) {
  const std::string name = GetParam();
  const fs::path dir = test::process_temp_path("caspr_setup_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path robot = fs::path(CDPR_SOURCE_DIR) / "studies/robots/caspr" / (name + ".json");
  bool ok = true;
  std::string why;
  auto r = run_cdpr("setup '" + robot.string() + "' --out scenario.json --quiet", dir);
  if (r.code != 0) {
    ok = false;
    why = "setup: " + r.err;
  } else {
    r = run_cdpr("check scenario.json", dir);
    if (r.code != 0) {
      ok = false;
      why = "check: " + r.out + r.err;
    } else {
      json sc = json::parse(read_file(dir / "scenario.json"));
      sc["simulator"]["t_end_s"] = 0.5;
      std::ofstream(dir / "short.json") << sc.dump(2);
      r = run_cdpr("simulate short.json --out sim --no-log --quiet", dir);
      if (r.code != 0) {
        ok = false;
        why = "simulate (exit " + std::to_string(r.code) + "): " + r.out + r.err;
      }
    }
  }
  const auto known = kCasprKnownFailures.find(name);
  if (known == kCasprKnownFailures.end())
    EXPECT_TRUE(ok) << name << ": " << why;
  else
    EXPECT_FALSE(ok) << name << " now works: remove it from kCasprKnownFailures (" << known->second
                     << ")";
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Shipped, CasprSetupTest, ::testing::ValuesIn(caspr_robots()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string s = i.param;
                           for (char& c : s)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return s;
                         });

}  // namespace
}  // namespace cdpr
