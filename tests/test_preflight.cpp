// `cdpr setup` (cdpr/sim/setup.hpp) and the pre-flight checks of `cdpr check`
// (cdpr/sim/preflight.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cdpr/io/robot_json.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/sim/preflight.hpp"
#include "cdpr/sim/setup.hpp"
#include "cdpr/sim/stability.hpp"
#include "cli_util.hpp"

namespace fs = std::filesystem;
using cdpr::test::run_cdpr;

namespace {

const std::string kRobots = std::string(CDPR_SOURCE_DIR) + "/studies/robots";

class PreflightTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = cdpr::test::process_temp_path("cdpr_preflight");
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  void write(const std::string& name, const nlohmann::json& j) const {
    std::ofstream(dir / name) << j.dump(2);
  }
  nlohmann::json paper() const {
    std::ifstream in(std::string(CDPR_SOURCE_DIR) + "/studies/scenarios/paper_helix.json");
    nlohmann::json j = nlohmann::json::parse(in);
    j["robot"] = kRobots + "/kntu_cdrpm.json";
    return j;
  }
  fs::path dir;
};

}  // namespace

// Every shipped robot: `cdpr setup` writes a scenario whose run, 1 s of it, does not diverge,
// and whose file states the rule behind each number.
TEST_F(PreflightTest, SetupOfEveryShippedRobotSimulates) {
  int robots = 0;
  for (const auto& e : fs::directory_iterator(kRobots)) {
    if (e.path().extension() != ".json") continue;
    ++robots;
    const std::string name = e.path().stem().string();
    const fs::path out = dir / (name + ".json");
    const auto s = run_cdpr("setup '" + e.path().string() + "' --out '" + out.string() + "'", dir);
    ASSERT_EQ(s.code, 0) << name << ": " << s.err;
    std::ifstream in(out);
    nlohmann::json j = nlohmann::json::parse(in);
    for (const char* rule : {"gains", "trajectory", "step", "start"})
      EXPECT_TRUE(j["rules"].contains(rule)) << name << ": rules." << rule;
    const double dt = j["simulator"]["dt_s"].get<double>();
    EXPECT_GT(dt, 0.0);
    EXPECT_LE(dt, cdpr::kSetupMaxStep_s);
    // The written scenario passes its own pre-flight check.
    const auto c = run_cdpr("check '" + out.string() + "'", dir);
    EXPECT_EQ(c.code, 0) << name << ": " << c.out;
    j["simulator"]["t_end_s"] = 1.0;
    write(name + "_short.json", j);
    const auto r = run_cdpr("simulate '" + (dir / (name + "_short.json")).string() +
                                "' --no-log --quiet --out '" + (dir / name).string() + "'",
                            dir);
    EXPECT_EQ(r.code, 0) << name << ": " << r.out << r.err;
    EXPECT_NE(r.out.find("ok"), std::string::npos) << name << ": " << r.out;
  }
  EXPECT_GE(robots, 5);
}

// The KNTU robot gets the paper's gains and, from its loop's RK4 limit, a step below it.
TEST(Setup, KntuRobotGetsThePaperGains) {
  const cdpr::RobotModel robot = cdpr::load_robot(kRobots + "/kntu_cdrpm.json");
  const cdpr::SetupResult s = cdpr::setup_scenario(robot, kRobots + "/kntu_cdrpm.json", "");
  EXPECT_DOUBLE_EQ(s.Kpw(0), 1e4);
  EXPECT_DOUBLE_EQ(s.Kvw(2), 1e3);
  EXPECT_DOUBLE_EQ(s.Kpj, 2e5);
  EXPECT_DOUBLE_EQ(s.Kvj, 2e4);
  EXPECT_DOUBLE_EQ(s.radius_m, 0.2);
  EXPECT_DOUBLE_EQ(s.duration_s, 4.0);
  EXPECT_LT(s.dt_s, s.rk4_max_step_s);
  EXPECT_EQ(s.shrinks, 0);
  EXPECT_EQ(s.scenario["trajectory"]["type"], "helix");
}

// A move far out of the frame: the first infeasible sample is named, the samples before it
// are feasible, and the named cable is outside its bounds there.
TEST(Preflight, PathOutOfTheFrameIsNamed) {
  const cdpr::RobotModel robot = cdpr::load_robot(kRobots + "/kntu_cdrpm.json");
  cdpr::Pose to;
  to.p_world = cdpr::Vec3(3.0, 0.0, 0.0);
  const auto traj = cdpr::make_point_to_point(cdpr::Pose{}, to, 3.0);
  const cdpr::CableOptions cables{false, false};
  const cdpr::PathCheck c = cdpr::check_path(robot, cables, *traj, 3.5);
  ASSERT_FALSE(c.feasible);
  EXPECT_GT(c.t_s, 0.0);
  EXPECT_FALSE(c.length);
  ASSERT_GE(c.cable, 0);
  const auto& b = robot.tension_bounds();
  EXPECT_TRUE(c.value < b.lo(c.cable) - 1e-6 || c.value > b.hi(c.cable) + 1e-6) << c.message();
  const std::string m = c.message();
  EXPECT_EQ(m.rfind("leaves the feasible workspace at t = ", 0), 0u) << m;
  EXPECT_NE(m.find("cable " + std::to_string(c.cable + 1) + " (cables[" + std::to_string(c.cable) +
                   "]) would need"),
            std::string::npos)
      << m;
  EXPECT_TRUE(cdpr::check_path(robot, cables, *traj, c.t_s - 0.011).feasible);
}

// A known answer: only cable 3 has a length limit, 2 cm above its home length, and the path
// moves the platform 0.2 m away from its frame anchor: cable 3 is the one named, with its length.
TEST(Preflight, LengthLimitNamesTheCable) {
  cdpr::RobotParams p = cdpr::load_robot(kRobots + "/kntu_cdrpm.json").params();
  const cdpr::RobotModel home(p);
  const cdpr::VecM L0 = cdpr::cable_lengths(home, cdpr::Pose{});
  p.cable_limits.resize(p.frame_anchors_m.size());
  p.cable_limits[2].length_max_m = L0(2) + 0.02;
  const cdpr::RobotModel robot(p);
  const cdpr::Vec3 away = (p.platform_anchors_m[2] - p.frame_anchors_m[2]).normalized();
  cdpr::Pose to;
  to.p_world = 0.2 * away;
  const auto traj = cdpr::make_point_to_point(cdpr::Pose{}, to, 2.0);
  const cdpr::PathCheck c = cdpr::check_path(robot, cdpr::CableOptions{false, false}, *traj, 2.5);
  ASSERT_FALSE(c.feasible);
  EXPECT_TRUE(c.length);
  EXPECT_EQ(c.cable, 2);
  EXPECT_GT(c.value, L0(2) + 0.02);
  EXPECT_NE(c.message().find("cable 3 (cables[2]) would be"), std::string::npos) << c.message();
}

// `cdpr check`: the paper scenario is clean; a helix far too large leaves the workspace; a step
// above RK4's limit is flagged; exit 1 for either.
TEST_F(PreflightTest, CheckVerdicts) {
  write("paper.json", paper());
  auto r = run_cdpr("check paper.json", dir);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("paper.json: clean"), std::string::npos) << r.out;

  nlohmann::json big = paper();
  big["trajectory"] = {{"type", "helix"}, {"radius_m", 2.0}, {"height_m", 0.2}};
  write("big.json", big);
  r = run_cdpr("check big.json", dir);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("the path leaves the feasible workspace at t = "), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("would need"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 of 1 run leaves the feasible workspace"), std::string::npos) << r.out;

  nlohmann::json fast = paper();
  fast["simulator"]["dt_s"] = 2e-4;
  write("fast.json", fast);
  r = run_cdpr("check fast.json", dir);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("above the continuous loop's largest stable step"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("hint: use simulator.dt_s <="), std::string::npos) << r.out;
}

// `cdpr study` prints the pre-flight summary first, runs anyway, and records each run's verdict
// in runs.csv's last column; --strict refuses to start.
TEST_F(PreflightTest, StudyRecordsTheVerdicts) {
  const fs::path spec = dir / "spec.json";
  cdpr::test::write_small_study(spec, R"([{"path": "trajectory.radius_m", "values": [0.05, 3.0]},
                {"path": "controller.type", "values": ["integrated"]}])",
                                "pf");
  auto r =
      run_cdpr("study '" + spec.string() + "' --quiet --out '" + (dir / "s").string() + "'", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("pre-flight: 1 of 2 runs leaves the feasible workspace"), std::string::npos)
      << r.out;
  std::istringstream runs(cdpr::test::read_file(dir / "s" / "runs.csv"));
  std::string header, a, b;
  std::getline(runs, header);
  std::getline(runs, a);
  std::getline(runs, b);
  EXPECT_EQ(header.substr(header.size() - 10), ",preflight") << header;
  EXPECT_EQ(a.substr(a.rfind(',') + 1), "clean") << a;
  EXPECT_EQ(b.substr(b.rfind(',') + 1, 9), "workspace") << b;
  r = run_cdpr(
      "study '" + spec.string() + "' --strict --quiet --out '" + (dir / "t").string() + "'", dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("--strict"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "t" / "runs.csv"));
}

// The study's pre-flight searches a run's gain_scale "auto" once and the run reuses it: the
// gains each run used are the rule's own for that run's scenario (auto_gain_scale, called
// here on the scenario alone), for two laws whose scales differ.
TEST_F(PreflightTest, StudyRunsReuseThePreflightsAutoGains) {
  const fs::path spec = dir / "spec.json";
  cdpr::test::write_small_study(spec, R"([{"path": "controller.type", "values": ["idc", "joint"]},
                {"path": "controller.gain_scale", "values": ["auto"]},
                {"path": "simulator.control", "values": [{"mode": "sampled", "rate_hz": 2000,
                  "delay_samples": 1}]}])",
                                "auto_once");
  const auto r =
      run_cdpr("study '" + spec.string() + "' --quiet --out '" + (dir / "s").string() + "'", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream csv(cdpr::test::read_file(dir / "s" / "runs.csv"));
  std::string header, line;
  std::getline(csv, header);
  std::vector<std::string> cols;
  for (std::stringstream h(header); std::getline(h, line, ',');) cols.push_back(line);
  const auto col = std::find(cols.begin(), cols.end(), "gain_scale") - cols.begin();
  ASSERT_LT(static_cast<std::size_t>(col), cols.size()) << header;
  std::vector<double> used;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    for (std::stringstream l(line); std::getline(l, header, ',');) f.push_back(header);
    ASSERT_GT(f.size(), static_cast<std::size_t>(col)) << line;
    used.push_back(std::stod(f[static_cast<std::size_t>(col)]));
  }
  ASSERT_EQ(used.size(), 2u);
  const nlohmann::json base = nlohmann::json::parse(cdpr::test::read_file(spec))["base"];
  int k = 0;
  for (const char* type : {"idc", "joint"}) {
    nlohmann::json j = base;
    j["controller"] = {{"type", type}, {"gain_scale", "auto"}};
    j["simulator"]["control"] = {{"mode", "sampled"}, {"rate_hz", 2000}, {"delay_samples", 1}};
    const cdpr::Scenario sc = cdpr::scenario_from_json(j, spec.string(), dir.string());
    const double s = cdpr::auto_gain_scale(sc, 2000.0, sc.controller.gain_margin);
    EXPECT_NEAR(used[static_cast<std::size_t>(k)], s, 1e-6 * s) << type;  // runs.csv: 7 digits
    ++k;
  }
  EXPECT_NE(used[0], used[1]);
}
