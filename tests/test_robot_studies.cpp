// The per-robot studies (docs/ROBOTS.md §Studies on every robot): every shipped robot's helix
// spec, shortened, simulates all four controllers without error, and a study that starts at an
// infeasible home pose stops before any run with an error naming the robot file and the pose.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cdpr/io/robot_json.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cli_util.hpp"

namespace {

namespace fs = std::filesystem;
using cdpr::test::CliResult;
using cdpr::test::read_file;
using cdpr::test::run_cdpr;

const fs::path kStudies = fs::path(CDPR_SOURCE_DIR) / "studies";

class RobotStudiesTest : public cdpr::test::TempDirTest {
 protected:
  RobotStudiesTest() : TempDirTest("cdpr_robot_studies_") {}
};

// The status column of runs.csv, one entry per run.
std::vector<std::string> statuses(const fs::path& runs_csv) {
  std::istringstream in(read_file(runs_csv));
  std::string line;
  std::getline(in, line);
  int col = 0;
  {
    std::istringstream h(line);
    std::string name;
    for (int k = 0; std::getline(h, name, ','); ++k)
      if (name == "status") col = k;
  }
  std::vector<std::string> out;
  while (std::getline(in, line)) {
    std::istringstream r(line);
    std::string cell;
    for (int k = 0; k <= col && std::getline(r, cell, ','); ++k) {
    }
    out.push_back(cell);
  }
  return out;
}

// The shipped specs with the helix cut to 0.2 s (0.25 s simulated) and its radius and rise by
// (0.2 s / T)^2, the wobble's
// amplitude too, which keeps the helix's accelerations: the robot, the scaled gains, the step
// and the start at home are the shipped ones. Every run must finish "ok" (not diverged, not
// failed): each robot holds its platform at home under gravity.
TEST_F(RobotStudiesTest, EveryShippedRobotSimulatesEachController) {
  int n = 0;
  for (const char* name : {"ipanema3", "cogiro", "acrobot", "ipanema1"}) {
    ++n;
    const fs::path shipped = kStudies / (std::string("robot_") + name + "_helix.json");
    nlohmann::json spec = nlohmann::json::parse(read_file(shipped));
    spec["name"] = std::string("short_") + name;
    spec["base"]["robot"] = (kStudies / spec["base"]["robot"].get<std::string>()).string();
    nlohmann::json& traj = spec["base"]["trajectory"];
    const double k = std::pow(0.2 / traj["duration_s"].get<double>(), 2);
    traj["radius_m"] = k * traj["radius_m"].get<double>();
    traj["height_m"] = k * traj["height_m"].get<double>();
    traj["amplitude_rad"] = k * 0.1;  // the helix's default wobble
    traj["duration_s"] = 0.2;
    spec["base"]["simulator"]["t_end_s"] = 0.25;
    spec["base"]["simulator"]["log_rate_hz"] = 0;
    spec.erase("logs");
    const fs::path path = dir_ / (std::string(name) + ".json");
    std::ofstream(path) << spec.dump(2);
    const CliResult r = run_cdpr("study '" + path.string() + "' --out out_" + name, dir_);
    ASSERT_EQ(r.code, 0) << name << ": " << r.err;
    const std::vector<std::string> st = statuses(dir_ / ("out_" + std::string(name)) / "runs.csv");
    ASSERT_EQ(st.size(), 4u) << name;
    for (const std::string& s : st) EXPECT_EQ(s, "ok") << name;
  }
  EXPECT_EQ(n, 4);
}

// The KNTU robot with every cable limited to 5 N cannot hold its 49 N weight at home (8 cables
// give at most 40 N): a study starting there stops before any run, exit status 2, naming the
// robot file and the home pose (a spec error: exit status 1); started elsewhere (the default p0 =
// (0, 0, -0.1) m) it is not refused by this check.
TEST_F(RobotStudiesTest, InfeasibleHomePoseStopsTheStudy) {
  nlohmann::json robot = nlohmann::json::parse(read_file(kStudies / "robots" / "kntu_cdrpm.json"));
  robot["tension_N"] = {{"min", 0.0}, {"max", 5.0}};
  std::ofstream(dir_ / "weak.json") << robot.dump();
  nlohmann::json spec = nlohmann::json::parse(read_file(kStudies / "robot_ipanema1_helix.json"));
  spec["name"] = "weak";
  spec["base"]["robot"] = "weak.json";
  spec["base"]["trajectory"]["duration_s"] = 0.05;
  spec["base"]["simulator"]["t_end_s"] = 0.05;
  spec.erase("logs");
  std::ofstream(dir_ / "home.json") << spec.dump(2);
  const CliResult r = run_cdpr("study home.json --out o", dir_);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("weak.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the home pose (p = 0, R = I)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("infeasible under gravity"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o" / "runs.csv"));

  spec["base"]["trajectory"].erase("p0_m");
  std::ofstream(dir_ / "away.json") << spec.dump(2);
  const CliResult a = run_cdpr("study away.json --out o2", dir_);
  EXPECT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.err.find("the home pose"), std::string::npos) << a.err;
  EXPECT_TRUE(fs::exists(dir_ / "o2" / "runs.csv"));
}

// The pulleys of studies/robots/ipanema3.json and cogiro.json are cdpyr's (radius 0.10 m,
// swivelling about z). The wrapped lengths at home are those of cdpyr's own pulley kinematics
// (cable-robots/cdpyr at ad908f9, src/cdpyr/analysis/kinematics/pulley.py,
// Pulley._vector_loop, evaluated with numpy at p = 0, R = I on the same anchors): free length
// plus radius x wrap angle.
TEST(ShippedPulleys, WrappedLengthsAtHomeAreCdpyrs) {
  const struct {
    const char* file;
    double L[8];
  } cases[] = {
      {"ipanema3.json",
       {10.440881158218, 10.281334773474, 10.219931208475, 10.338179719044, 9.559804491379,
        9.208649392471, 9.225910946242, 9.574557763438}},
      {"cogiro.json",
       {9.842970328218, 9.271182120552, 9.527281877051, 9.560683733364, 9.868380640874,
        9.285468253519, 9.601995466975, 9.648361808229}},
  };
  for (const auto& c : cases) {
    const cdpr::RobotModel robot = cdpr::load_robot((kStudies / "robots" / c.file).string());
    cdpr::KinematicsData kd(robot);
    cdpr::inverse_kinematics(robot, cdpr::Pose{}, kd);
    ASSERT_EQ(kd.L.size(), 8);
    for (int i = 0; i < 8; ++i) EXPECT_NEAR(kd.L[i], c.L[i], 1e-9) << c.file << " cable " << i;
  }
}

}  // namespace
