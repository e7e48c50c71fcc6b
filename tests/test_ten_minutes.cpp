// "Your robot in ten minutes": what a first-time user meets. Where a study writes without
// --out, progress on a terminal and in a log file, cables named one way, the lost motion of a
// rank-deficient layout in words, and workspace defaults taken from the robot file.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cdpr/io/progress.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cli_util.hpp"

namespace fs = std::filesystem;
using cdpr::test::read_file;
using cdpr::test::run_cdpr;

namespace {

class TenMinutesTest : public cdpr::test::TempDirTest {
 protected:
  TenMinutesTest() : TempDirTest("ten_minutes_") {}
};

// A study without --out writes into ./cdpr-out/<name>/ of the working directory, never into a
// results/ folder there.
TEST_F(TenMinutesTest, StudyWithoutOutWritesIntoCdprOut) {
  cdpr::test::write_small_study(dir_ / "spec.json",
                                R"([{"path": "controller.type", "values": ["joint"]}])", "first");
  const auto r = run_cdpr("study spec.json --threads 1", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "cdpr-out" / "first" / "runs.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "cdpr-out" / "first" / "journal.jsonl"));
  EXPECT_FALSE(fs::exists(dir_ / "results"));
  EXPECT_NE(r.err.find("cdpr-out/first"), std::string::npos) << r.err;
}

// Cables are named by their 1-based number and their 0-based JSON path.
TEST(CableNames, NumberInWordsBesideTheJsonPath) {
  EXPECT_EQ(cdpr::cable_name(3), "cable 4 (cables[3])");
  EXPECT_EQ(cdpr::name_cables("r.json: cables[3].frame_anchor_m: expected 3 numbers"),
            "r.json: cable 4 (cables[3].frame_anchor_m): expected 3 numbers");
  EXPECT_EQ(cdpr::name_cables("r.json: cables[5]: duplicates cables[2]: the same"),
            "r.json: cable 6 (cables[5]): duplicates cable 3 (cables[2]): the same");
  EXPECT_EQ(cdpr::name_cables("x: cables[0].platform_anchor_m[1]: a string"),
            "x: cable 1 (cables[0].platform_anchor_m[1]): a string");
  // Idempotent, and other arrays or a bare "cables" are left alone.
  const std::string once = cdpr::name_cables("a: cables[9].pulley.axis: b");
  EXPECT_EQ(cdpr::name_cables(once), once);
  EXPECT_EQ(cdpr::name_cables("cables: expected 7; my_cables[2]"),
            "cables: expected 7; my_cables[2]");
}

// The robot file's error names the cable both ways.
TEST_F(TenMinutesTest, RobotErrorNamesTheCableInWords) {
  nlohmann::json j = nlohmann::json::parse(
      read_file(fs::path(CDPR_SOURCE_DIR) / "studies/robots/kntu_cdrpm.json"));
  j["cables"][3]["frame_anchor_m"] = {1.0, 2.0};
  std::ofstream(dir_ / "r.json") << j.dump();
  const auto r = run_cdpr("robot r.json", dir_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("r.json: cable 4 (cables[3].frame_anchor_m): expected 3 numbers"),
            std::string::npos)
      << r.err;
}

// A layout built here that loses a known motion: the error names it in words.
cdpr::RobotParams layout(const std::function<cdpr::Vec3(const cdpr::Vec3&)>& platform_anchor,
                         double z_of_frame) {
  cdpr::RobotParams p = cdpr::default_robot_params();
  for (std::size_t i = 0; i < p.frame_anchors_m.size(); ++i) {
    const double ang = 2.0 * M_PI * static_cast<double>(i) / 8.0;
    p.frame_anchors_m[i] = cdpr::Vec3(2.0 * std::cos(ang), 1.5 * std::sin(ang), z_of_frame);
    p.platform_anchors_m[i] = platform_anchor(p.frame_anchors_m[i]);
  }
  return p;
}

// A platform anchor 0.1 m from the centre at height z, its direction the frame anchor's turned
// by 30 degrees about z (not radial, so the cables also resist rotation about z).
cdpr::Vec3 turned(const cdpr::Vec3& a, double z) {
  const double c = std::cos(M_PI / 6.0), s = std::sin(M_PI / 6.0);
  const cdpr::Vec3 d = cdpr::Vec3(c * a.x() - s * a.y(), s * a.x() + c * a.y(), 0.0).normalized();
  return cdpr::Vec3(0.1 * d.x(), 0.1 * d.y(), z);
}

std::string rank_error(const cdpr::RobotParams& p) {
  try {
    const cdpr::RobotModel r(p, "built.json");
  } catch (const cdpr::ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(LostMotion, CablesAtTheCentreLoseEveryRotation) {
  // Frame anchors spread in 3-D, every cable ending at the platform's centre.
  cdpr::RobotParams p = cdpr::default_robot_params();
  for (auto& b : p.platform_anchors_m) b = cdpr::Vec3::Zero();
  const std::string e = rank_error(p);
  EXPECT_NE(e.find("built.json: cables: the layout's Jacobian is rank-deficient at the home pose"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("the cables cannot resist rotation about x, rotation about y or rotation "
                   "about z"),
            std::string::npos)
      << e;
  EXPECT_EQ(e.find("translation"), std::string::npos) << e;
}

TEST(LostMotion, CablesInThePlaneThroughTheCentreLoseTheOutOfPlaneMotions) {
  // Every anchor in the plane z = 0: the platform can move along z and tilt about x and y.
  const std::string e = rank_error(layout([](const cdpr::Vec3& a) { return turned(a, 0.0); }, 0.0));
  for (const char* w : {"translation along z", "rotation about x", "rotation about y"})
    EXPECT_NE(e.find(w), std::string::npos) << w << ": " << e;
  EXPECT_EQ(e.find("translation along x"), std::string::npos) << e;
  EXPECT_EQ(e.find("mix"), std::string::npos) << e;
}

TEST(LostMotion, CablesInAPlaneAboveTheCentreLoseMixedMotions) {
  // Every anchor in the plane z = 0.1 m (the platform half size): a tilt about x there moves the
  // centre along y, so the lost motions are mixes of a rotation and a translation.
  const std::string e = rank_error(layout([](const cdpr::Vec3& a) { return turned(a, 0.1); }, 0.1));
  EXPECT_NE(e.find("translation along z"), std::string::npos) << e;
  EXPECT_NE(e.find("a mix of"), std::string::npos) << e;
  EXPECT_NE(e.find("rotation about x"), std::string::npos) << e;
  EXPECT_NE(e.find("rotation about y"), std::string::npos) << e;
}

// The shipped ACROBOT (1 kg, a frame of 1.18 x 1.19 x 1.33 m) with every workspace default: the
// position box comes from its frame and the disturbance box from its weight, so the scan has
// feasible poses, the home pose among them (the grid's middle point).
TEST_F(TenMinutesTest, AcrobotWorksWithTheWorkspaceDefaults) {
  const std::string robot = std::string(CDPR_SOURCE_DIR) + "/studies/robots/acrobot.json";
  // Coarse grids (odd counts: the home pose is the middle point), every other option default.
  const auto r = run_cdpr("workspace '" + robot + "' --n 5,5,3 --out p.csv", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("75 poses"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("feasible fraction 0.0000"), std::string::npos) << r.out;
  // The box: the frame's half sizes less the platform's 0.354 m; the home pose is feasible.
  std::istringstream in(read_file(dir_ / "p.csv"));
  std::string line;
  std::getline(in, line);  // header
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  int home_feasible = -1;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_GE(v.size(), 10u) << line;
    const Eigen::Vector3d p(v[0], v[1], v[2]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    if (p.norm() < 1e-9) home_feasible = static_cast<int>(v[8]);
  }
  EXPECT_NEAR(hi.x(), 0.59 - 0.354, 1e-6);
  EXPECT_NEAR(hi.y(), 0.595 - 0.354, 1e-6);
  EXPECT_NEAR(hi.z(), 0.665 - 0.354, 1e-6);
  EXPECT_NEAR(lo.x(), -hi.x(), 1e-9);
  EXPECT_EQ(home_feasible, 1);
  // The old absolute box (+-10 N, +-1 N m) is ten times ACROBOT's 0.98 N default: nothing is
  // feasible in it, which is why the default follows the weight.
  const auto old =
      run_cdpr("workspace '" + robot + "' --n 5,5,3 --force 10 --moment 1 --out q.csv", dir_);
  ASSERT_EQ(old.code, 0) << old.err;
  EXPECT_NE(old.out.find("feasible fraction 0.0000"), std::string::npos) << old.out;
  const auto o =
      run_cdpr("workspace '" + robot + "' --mode orientation --n-rot 3 --out o.csv", dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.out.find("feasible fraction 0.0000"), std::string::npos) << o.out;
  const auto v = run_cdpr(
      "workspace '" + robot + "' --mode volume --resolution 0.1 --ray-level 1 --out v.csv", dir_);
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_EQ(v.out.find("grid volume 0.0000"), std::string::npos) << v.out;
}

// A grid over the limit is refused with the nearest value that fits.
TEST_F(TenMinutesTest, WorkspaceLimitsSuggestTheNearestValueThatFits) {
  const std::string ws = "workspace '" + std::string(CDPR_SOURCE_DIR) +
                         "/studies/robots/kntu_cdrpm.json' --out x.csv ";
  // The volume box is the frame, 2 x 4 x 1 m: 0.0094 m cells are 213 x 426 x 107 = 9.7e6 (fit),
  // 0.0093 m cells 216 x 431 x 108 = 1.005e7 (do not).
  auto r = run_cdpr(ws + "--mode volume --resolution 0.001", dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("use 0.0094 or coarser"), std::string::npos) << r.err;
  r = run_cdpr(ws + "--mode volume --resolution 0.0093", dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("1e7 grid cells"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("use 0.0094 or coarser"), std::string::npos) << r.err;
  // 300^3 = 2.7e7 poses; 215^3 = 9.94e6 fit, 216^3 = 1.008e7 do not.
  r = run_cdpr(ws + "--n 300,300,300", dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("use 215,215,215 or fewer"), std::string::npos) << r.err;
  r = run_cdpr(ws + "--n 10,10,200000", dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("2e+07 poses): use 10,10,100000 or fewer"), std::string::npos) << r.err;
}

// What a Progress wrote to its stream.
std::string written(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  for (int c; (c = std::fgetc(f)) != EOF;) s += static_cast<char>(c);
  return s;
}

// On a terminal: one line redrawn in place with "\r", at most every 0.25 s, ended by finish.
TEST(Progress, OnATerminalABarRedrawnInPlace) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    cdpr::Progress p("simulate", f, true);
    EXPECT_TRUE(p.terminal());
    p.update_at(0.1, 0.0, "(t = 1 s)");
    p.update_at(0.2, 0.1);  // too soon: not drawn
    p.update_at(0.356, 0.5, "(t = 3.56 s)");
    const std::string s = written(f);
    EXPECT_EQ(s.find('\n'), std::string::npos) << s;
    EXPECT_EQ(std::count(s.begin(), s.end(), '\r'), 2) << s;
    EXPECT_NE(s.find("\rsimulate: [###"), std::string::npos) << s;
    EXPECT_NE(s.find(" 35.6% (t = 3.56 s)"), std::string::npos) << s;
    EXPECT_EQ(s.find("20.0%"), std::string::npos) << s;
    p.finish_at(1.0);
  }
  const std::string s = written(f);
  EXPECT_NE(s.find("100.0%"), std::string::npos) << s;
  EXPECT_EQ(s.back(), '\n') << s;
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 1) << s;
  std::fclose(f);
}

// In a log: whole lines at each tenth and every 30 s, none in the first 2 s, never "\r".
TEST(Progress, InALogWholeLinesAtEachTenthAndEvery30s) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  cdpr::Progress p("workspace", f, false);
  EXPECT_FALSE(p.terminal());
  p.update_at(0.5, 1.0);              // within the grace: nothing
  p.update_at(0.55, 2.5);             // a line
  p.update_at(0.58, 3.0);             // the same tenth: nothing
  p.update_at(0.59, 33.0);            // 30 s since the last line: a line
  p.update_at(0.61, 33.5, "(more)");  // a new tenth: a line
  p.finish_at(40.0);
  EXPECT_EQ(written(f),
            "workspace: 55.0%\nworkspace: 59.0%\nworkspace: 61.0% (more)\nworkspace: 100.0%\n");
  std::fclose(f);
  // A run done within the grace leaves the log empty.
  std::FILE* g = std::tmpfile();
  cdpr::Progress q("workspace", g, false);
  q.update_at(0.5, 0.5);
  q.finish_at(1.0);
  EXPECT_EQ(written(g), "");
  std::fclose(g);
}

// A command with stderr in a file (not a terminal) that runs past the 2 s grace: progress lines,
// each ending in "\n", and no "\r" anywhere.
TEST_F(TenMinutesTest, ProgressInALogFileHasNoCarriageReturn) {
  const std::string robot = std::string(CDPR_SOURCE_DIR) + "/studies/robots/kntu_cdrpm.json";
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_cdpr("workspace '" + robot + "' --n 20,20,5 --out big.csv", dir_);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  std::istringstream lines(r.err);
  int n = 0;
  for (std::string line; std::getline(lines, line);) {
    EXPECT_EQ(line.rfind("workspace: ", 0), 0u) << line;
    ++n;
  }
  if (!r.err.empty()) {
    EXPECT_EQ(r.err.back(), '\n');
  }
  // Past the 2 s grace (a loaded machine's test; an idle one may be quicker): a line at 100 %.
  if (wall > 3.0) {
    EXPECT_GE(n, 2) << r.err;
    EXPECT_NE(r.err.find("workspace: 100.0%\n"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '%'), n) << r.err;
  }
  // --quiet: nothing.
  const auto q = run_cdpr("workspace '" + robot + "' --n 20,20,5 --quiet --out q.csv", dir_);
  ASSERT_EQ(q.code, 0) << q.err;
  EXPECT_EQ(q.err, "");
}

}  // namespace
