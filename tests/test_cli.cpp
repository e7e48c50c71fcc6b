// The `cdpr` command line (CLI11): `--` ends the options, an option's value is never taken for
// --help, and bad values and unknown options are one-line errors naming them, exit status 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cdpr/io/robot_json.hpp"
#include "cli_util.hpp"

namespace {

namespace fs = std::filesystem;
using cdpr::test::CliResult;
using cdpr::test::read_file;
using cdpr::test::run_cdpr;

const std::string kRobot = std::string(CDPR_SOURCE_DIR) + "/studies/robots/kntu_cdrpm.json";

class CliTest : public cdpr::test::TempDirTest {
 protected:
  CliTest() : TempDirTest("cdpr_cli_") {}
};

// One line on stderr that names `needle` twice at most: the message, not a help text.
void expect_one_line_error(const CliResult& r, const std::string& needle) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST_F(CliTest, DoubleDashEndsTheOptions) {
  fs::copy_file(kRobot, dir_ / "-r.json");
  // Without `--`, "-r.json" reads as an option, and there is none such.
  const CliResult opt = run_cdpr("robot -r.json", dir_);
  EXPECT_EQ(opt.code, 2) << opt.err;
  // After `--` it is the positional, and `--` itself is no positional.
  const CliResult pos = run_cdpr("robot -- -r.json", dir_);
  EXPECT_EQ(pos.code, 0) << pos.err;
  EXPECT_EQ(pos.out.rfind("-r.json: valid\n", 0), 0u) << pos.out;
  const CliResult plain = run_cdpr("robot -- '" + kRobot + "'", dir_);
  EXPECT_EQ(plain.code, 0) << plain.err;
}

TEST_F(CliTest, HelpAsAnOptionValueIsAValue) {
  // A 2 x 2 x 2 scan into a file named "--help": the header and 8 rows.
  const CliResult r = run_cdpr("workspace '" + kRobot + "' --n 2,2,2 --out --help", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("usage:"), std::string::npos) << r.out;
  const std::string csv = read_file(dir_ / "--help");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9) << csv;
  // --help in an option's place is a help request, and runs nothing.
  const CliResult h = run_cdpr("workspace '" + kRobot + "' --help --out x.csv", dir_);
  EXPECT_EQ(h.code, 0);
  EXPECT_EQ(h.out.rfind("usage: cdpr workspace ROBOT.json", 0), 0u) << h.out;
  EXPECT_FALSE(fs::exists(dir_ / "x.csv"));
}

TEST_F(CliTest, NonNumbersToNumericOptionsAreErrorsNamingTheOption) {
  const CliResult f = run_cdpr("workspace '" + kRobot + "' --out x.csv --force abc", dir_);
  expect_one_line_error(f, "--force: expected a number >= 0, got \"abc\"");
  EXPECT_FALSE(fs::exists(dir_ / "x.csv"));
  const std::string spec = std::string(CDPR_SOURCE_DIR) + "/studies/paper.json";
  const CliResult t = run_cdpr("study '" + spec + "' --out o --threads two", dir_);
  expect_one_line_error(t, "--threads: expected an integer in 0..4096, got \"two\"");
  const CliResult n = run_cdpr("study '" + spec + "' --out o --threads -1", dir_);
  expect_one_line_error(n, "--threads: expected an integer in 0..4096, got \"-1\"");
  const CliResult s = run_cdpr("study '" + spec + "' --out o --shard 3", dir_);
  expect_one_line_error(s, "--shard: expected K/N or auto/N, got \"3\"");
  const CliResult v = run_cdpr("workspace '" + kRobot + "' --out x.csv --lo 1,2", dir_);
  expect_one_line_error(v, "--lo: expected x,y,z, got \"1,2\"");
  EXPECT_FALSE(fs::exists(dir_ / "o"));  // nothing ran
}

TEST_F(CliTest, UnknownOptionsAreErrorsNamingThem) {
  expect_one_line_error(run_cdpr("robot '" + kRobot + "' --bogus", dir_), "--bogus");
  // An option of `cdpr study` is not one of `cdpr study merge`.
  const std::string spec = std::string(CDPR_SOURCE_DIR) + "/studies/paper.json";
  expect_one_line_error(run_cdpr("study merge '" + spec + "' --threads 2", dir_), "--threads");
}

TEST_F(CliTest, HelpListsEveryCommandAndUnknownCommandsFail) {
  const CliResult top = run_cdpr("--help", dir_);
  EXPECT_EQ(top.code, 0);
  for (const char* c : {"identify", "robot", "simulate", "study", "workspace"})
    EXPECT_NE(top.out.find(std::string("\n  ") + c + " "), std::string::npos) << c;
  const CliResult none = run_cdpr("", dir_);
  EXPECT_EQ(none.code, 2);
  EXPECT_EQ(none.err, top.out);
  const CliResult bad = run_cdpr("simulat", dir_);
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.err.rfind("cdpr: unknown command \"simulat\"", 0), 0u) << bad.err;
  const CliResult merge = run_cdpr("study merge --help", dir_);
  EXPECT_EQ(merge.code, 0);
  EXPECT_EQ(merge.out.rfind("usage: cdpr study merge SPEC.json", 0), 0u) << merge.out;
}

TEST_F(CliTest, MissingArgumentsAreCommandLineErrors) {
  expect_one_line_error(run_cdpr("robot", dir_), "ROBOT.json is required");
  expect_one_line_error(run_cdpr("workspace '" + kRobot + "'", dir_), "--out is required");
  expect_one_line_error(run_cdpr("robot nope.json", dir_), "nope.json");
  expect_one_line_error(run_cdpr("study", dir_), "expected one study spec JSON file");
}

}  // namespace

namespace {

// `cdpr robot` on every shipped robot: it loads and the summary runs. Wrench closure is known
// for each layout without the program: the suspended ones (every frame anchor above every
// platform anchor at home, checked here) cannot pull the platform down, the others surround it.
TEST_F(CliTest, RobotSummaryOnEveryShippedRobot) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(CDPR_SOURCE_DIR) / "studies/robots")) {
    if (e.path().extension() != ".json") continue;
    ++n;
    const std::string file = e.path().string();
    const CliResult r = run_cdpr("robot '" + file + "'", dir_);
    ASSERT_EQ(r.code, 0) << file << ": " << r.err;
    EXPECT_EQ(r.out.rfind(file + ": valid\n", 0), 0u) << r.out;
    for (const char* part :
         {"condition number of W at home: ", "home pose under gravity: ", "tension slack at home: ",
          "wrench closure at home: ", "cable lengths at home: "})
      EXPECT_NE(r.out.find(part), std::string::npos) << file << " lacks " << part << "\n" << r.out;
    const cdpr::RobotModel robot = cdpr::load_robot(file);
    const bool suspended =
        robot.frame_anchors().row(2).minCoeff() > robot.platform_anchors().row(2).maxCoeff();
    EXPECT_NE(r.out.find(suspended ? "wrench closure at home: no" : "wrench closure at home: yes"),
              std::string::npos)
        << file << "\n"
        << r.out;
    // Every shipped robot can hold its platform at home.
    EXPECT_NE(r.out.find("home pose under gravity: feasible"), std::string::npos) << file << "\n"
                                                                                  << r.out;
    EXPECT_EQ(r.err, "") << file;
  }
  EXPECT_GE(n, 5);
}

// Per-cable limits in the summary: a length range cable 2 misses at home, a tension maximum
// below what holding the 49 N weight needs from 8 cables (at most 8 x 5 N = 40 N in total):
// infeasible, a warning on stderr, still exit status 0.
TEST_F(CliTest, RobotSummaryReportsLimits) {
  nlohmann::json j = nlohmann::json::parse(read_file(kRobot));
  j["cables"][2]["length_m"] = {{"max", 1.0}};  // home length sqrt(0.9^2 + 1.9^2 + 0.4^2) m
  const std::string ok_path = (dir_ / "lengths.json").string();
  std::ofstream(ok_path) << j.dump();
  const CliResult r = run_cdpr("robot lengths.json", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("1 outside their limits: cable 3 (cables[2])"), std::string::npos) << r.out;
  // The table numbers cables from 1 and names the JSON path beside it.
  EXPECT_NE(r.out.find("\n      3  cables[2]  "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("NO"), std::string::npos) << r.out;

  j["tension_N"] = {{"min", 0.0}, {"max", 5.0}};
  std::ofstream((dir_ / "weak.json").string()) << j.dump();
  const CliResult w = run_cdpr("robot weak.json", dir_);
  ASSERT_EQ(w.code, 0) << w.err;
  EXPECT_NE(w.out.find("home pose under gravity: INFEASIBLE"), std::string::npos) << w.out;
  EXPECT_NE(w.err.find("warning: weak.json: the home pose is infeasible"), std::string::npos)
      << w.err;
}

}  // namespace
