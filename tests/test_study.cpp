// The study runner, driven through the `cdpr` program as a user would: determinism across
// thread counts, resume after an interruption, bad-spec errors before any run.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.hpp"

namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Cli {
  int code;
  std::string err;
};

Cli cdpr(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string cmd = std::string(CDPR_CLI) + " " + args + " 2>" + err.string() + " >/dev/null";
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, read(err)};
}

class StudyTest : public cdpr::test::TempDirTest {
 protected:
  StudyTest() : TempDirTest("cdpr_study_") {}

  // A small, fast study: 2 controllers x 3 durations of a short helix, one sampled run that
  // diverges at the paper's gains.
  fs::path write_spec(const std::string& axes, const std::string& name = "small") {
    const fs::path p = dir_ / (name + ".json");
    cdpr::test::write_small_study(p, axes, name);
    return p;
  }
};

const char* kAxes = R"([
  {"path": "controller.type", "values": ["idc", "integrated"]},
  {"path": "trajectory.duration_s", "values": [0.2, 0.25, 0.3]}])";

TEST_F(StudyTest, TablesAreByteIdenticalForOneAndTwoThreads) {
  const fs::path spec = write_spec(kAxes);
  ASSERT_EQ(
      cdpr("study " + spec.string() + " --quiet --threads 1 --out " + (dir_ / "t1").string(), dir_)
          .code,
      0);
  ASSERT_EQ(
      cdpr("study " + spec.string() + " --quiet --threads 2 --out " + (dir_ / "t2").string(), dir_)
          .code,
      0);
  for (const char* f : {"runs.csv", "norms.csv", "norms.json", "norms.md",
                        "ratio_integrated_to_idc.csv", "REPORT.md", "logs/run_3.csv"}) {
    const std::string a = read(dir_ / "t1" / f), b = read(dir_ / "t2" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, b) << f;
  }
  EXPECT_EQ(read(dir_ / "t1" / "runs.csv").find(",diverged,"), std::string::npos);  // real runs
  // 6 runs and a header.
  const std::string runs = read(dir_ / "t1" / "runs.csv");
  EXPECT_EQ(std::count(runs.begin(), runs.end(), '\n'), 7);
}

TEST_F(StudyTest, ResumeRedoesNothingFinishedAndLosesNothing) {
  const fs::path spec = write_spec(kAxes);
  const fs::path full = dir_ / "full", part = dir_ / "part";
  ASSERT_EQ(cdpr("study " + spec.string() + " --quiet --out " + full.string(), dir_).code, 0);
  ASSERT_EQ(cdpr("study " + spec.string() + " --quiet --out " + part.string(), dir_).code, 0);
  // Interrupt after 4 of 6 runs: keep the header and 4 records, then a line torn mid-write.
  std::istringstream lines(read(part / "journal.jsonl"));
  std::string line, kept;
  for (int k = 0; k < 5 && std::getline(lines, line); ++k) kept += line + "\n";
  std::getline(lines, line);
  kept += line.substr(0, line.size() / 2);
  std::ofstream(part / "journal.jsonl", std::ios::trunc) << kept;
  ASSERT_EQ(cdpr("study " + spec.string() + " --quiet --out " + part.string(), dir_).code, 0);
  EXPECT_EQ(read(part / "runs.csv"), read(full / "runs.csv"));
  const std::string manifest = read(part / "manifest.json");
  EXPECT_NE(manifest.find("\"runs_this_invocation\": 2"), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("\"runs_resumed\": 4"), std::string::npos);
  // The journal now holds each run exactly once.
  const std::string j = read(part / "journal.jsonl");
  for (int id = 0; id < 6; ++id) {
    const std::string key = "\"run_id\":" + std::to_string(id) + ",";
    const auto first = j.find(key);
    ASSERT_NE(first, std::string::npos) << id;
    EXPECT_EQ(j.find(key, first + 1), std::string::npos) << id;
  }
  // A second resume runs nothing.
  ASSERT_EQ(cdpr("study " + spec.string() + " --quiet --out " + part.string(), dir_).code, 0);
  EXPECT_NE(read(part / "manifest.json").find("\"runs_this_invocation\": 0"), std::string::npos);
}

TEST_F(StudyTest, ResumeRefusesAChangedSpec) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(
      cdpr("study " + write_spec(kAxes).string() + " --quiet --out " + out.string(), dir_).code, 0);
  const Cli r =
      cdpr("study " + write_spec(R"([{"path": "controller.type", "values": ["idc"]}])").string() +
               " --quiet --out " + out.string(),
           dir_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("belongs to another version of the spec"), std::string::npos) << r.err;
}

TEST_F(StudyTest, BadSpecsFailBeforeAnyRun) {
  struct Case {
    const char* axes;
    const char* needle;
  } cases[] = {
      {R"([{"path": "trajectory.radius", "values": [0.1]}])", "trajectory.radius: unknown field"},
      {R"([{"path": "controller.type", "values": []}])", "axes[0]: empty axis"},
      {R"([{"path": "controller.type", "values": ["pid"]}])",
       "controller.type: expected one of \"joint\", \"workspace\", \"idc\", \"integrated\", "
       "\"idc_integral\", \"idc_eso\", \"adaptive\", got \"pid\""},
      {R"([{"path": "controller.type", "values": ["idc"], "range": [1, 2]}])",
       "axes[0].range: unknown field"},
      {R"([{"zip": [{"path": "trajectory.radius_m", "values": [0.1, 0.2]},
                    {"path": "trajectory.height_m", "values": [0.1]}]}])",
       "zipped axes must have equal lengths"},
  };
  for (const auto& c : cases) {
    const fs::path out = dir_ / "never";
    const Cli r =
        cdpr("study " + write_spec(c.axes).string() + " --quiet --out " + out.string(), dir_);
    EXPECT_EQ(r.code, 1) << c.axes;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("small.json"), std::string::npos) << r.err;  // names the file
    EXPECT_FALSE(fs::exists(out)) << c.axes;                          // nothing ran
  }
}

TEST_F(StudyTest, ADivergedRunIsARowAndTheStudyGoesOn) {
  const fs::path spec = write_spec(R"([
    {"path": "simulator.control", "values": [{"mode": "continuous"}, {"mode": "sampled", "rate_hz": 100}]}])");
  ASSERT_EQ(cdpr("study " + spec.string() + " --quiet --out " + (dir_ / "o").string(), dir_).code,
            0);
  const std::string runs = read(dir_ / "o" / "runs.csv");
  EXPECT_NE(runs.find(",integrated,ok,"), std::string::npos) << runs;
  EXPECT_NE(runs.find(",integrated,diverged,"), std::string::npos) << runs;
  // REPORT.md says why, in words; the console does too (without --quiet).
  const std::string rep = read(dir_ / "o" / "REPORT.md");
  const std::size_t sec = rep.find("## Runs that ended badly\n\n- run 1 (simulator.control = ");
  ASSERT_NE(sec, std::string::npos) << rep;
  EXPECT_NE(rep.find("): diverged: ", sec), std::string::npos) << rep;
  EXPECT_EQ(rep.find("- run 0 "), std::string::npos) << rep;  // the clean run is not listed
  const Cli loud = cdpr("study " + spec.string() + " --out " + (dir_ / "o").string(), dir_);
  EXPECT_NE(loud.err.find("study small: run 1 (simulator.control = "), std::string::npos)
      << loud.err;
}

TEST_F(StudyTest, AllCleanRunsHaveNoBadRunsSection) {
  ASSERT_EQ(
      cdpr("study " + write_spec(kAxes).string() + " --quiet --out " + (dir_ / "c").string(), dir_)
          .code,
      0);
  EXPECT_EQ(read(dir_ / "c" / "REPORT.md").find("ended badly"), std::string::npos);
}

// Interference along the path (simulator.check_interference) gets its own runs.csv columns, and
// only then. At and near home the default robot's closest cables are neighbouring corners 0.2 m
// apart: 1 mm cables never touch, cables of radius 0.15 m touch at every checked step.
TEST_F(StudyTest, RunsCountInterferenceWhenTheyCheckIt) {
  ASSERT_EQ(
      cdpr("study " + write_spec(kAxes).string() + " --quiet --out " + (dir_ / "a").string(), dir_)
          .code,
      0);
  EXPECT_EQ(read(dir_ / "a" / "runs.csv").find("interference"), std::string::npos);
  const fs::path spec = write_spec(R"([
    {"path": "simulator.check_interference", "values": [true]},
    {"path": "simulator.interference_cable_radius_m", "values": [0.001, 0.15]}])",
                                   "interference");
  ASSERT_EQ(cdpr("study " + spec.string() + " --quiet --out " + (dir_ / "b").string(), dir_).code,
            0);
  std::istringstream runs(read(dir_ / "b" / "runs.csv"));
  std::string header, line;
  std::getline(runs, header);
  const std::string cols =
      ",interference_checked_steps,interference_steps,interference_cable_cable_steps,"
      "interference_cable_platform_steps,interference_min_cable_distance_m,preflight";
  ASSERT_GE(header.size(), cols.size());
  EXPECT_EQ(header.substr(header.size() - cols.size()), cols);
  std::vector<std::vector<std::string>> tails;  // the last 5 fields of each row (numbers)
  while (std::getline(runs, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_GE(f.size(), 6u);
    tails.emplace_back(f.end() - 6, f.end() - 1);  // before the preflight column
  }
  ASSERT_EQ(tails.size(), 2u);
  for (const auto& t : tails) {
    EXPECT_GT(std::stod(t[0]), 0.0);                  // steps checked
    EXPECT_EQ(std::stod(t[3]), 0.0);                  // no cable crosses the platform
    EXPECT_NEAR(std::stod(t[4]), 0.2, 0.01) << t[4];  // closest pair
  }
  EXPECT_EQ(std::stod(tails[0][1]), 0.0);                     // 1 mm: clear
  EXPECT_EQ(std::stod(tails[1][1]), std::stod(tails[1][0]));  // 0.15 m: every step
  EXPECT_EQ(std::stod(tails[1][2]), std::stod(tails[1][0]));
}

// The pose estimator (simulator.control.estimator) gets its own runs.csv columns, and only for
// a study that has one in the loop; its wall times stay out of the table, which is then still
// byte-identical for any thread count. Exact lengths under continuous control: the estimate is
// the true pose.
TEST_F(StudyTest, RunsReportTheEstimatorWhenOneIsInTheLoop) {
  const fs::path spec = write_spec(R"([
    {"path": "simulator.control.estimator", "values": ["true_pose", "forward_kinematics"]}])",
                                   "estimator");
  ASSERT_EQ(cdpr("study " + spec.string() + " --quiet --out " + (dir_ / "e").string(), dir_).code,
            0);
  std::istringstream runs(read(dir_ / "e" / "runs.csv"));
  std::string header, line;
  std::getline(runs, header);
  const std::string cols =
      ",estimator_calls,estimator_failed,estimator_inconsistent,estimator_mean_iterations,"
      "estimator_rms_position_m,estimator_max_position_m,estimator_rms_rotation_deg,"
      "estimator_max_rotation_deg,preflight";
  ASSERT_GE(header.size(), cols.size());
  EXPECT_EQ(header.substr(header.size() - cols.size()), cols);
  EXPECT_EQ(header.find("_us"), std::string::npos) << header;
  std::vector<std::vector<std::string>> tails;  // the last 8 fields of each row
  while (std::getline(runs, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_GE(f.size(), 9u);
    tails.emplace_back(f.end() - 9, f.end() - 1);  // before the preflight column
  }
  ASSERT_EQ(tails.size(), 2u);
  for (const std::string& x : tails[0]) EXPECT_EQ(x, "nan");  // true_pose: no estimator
  const auto& t = tails[1];
  EXPECT_EQ(std::stod(t[0]), 4.0 * 7000 + 1);  // every RK4 stage of 0.35 s at 5e-5 s, and the end
  EXPECT_EQ(std::stod(t[1]), 0.0);
  EXPECT_EQ(std::stod(t[2]), 0.0);
  EXPECT_GT(std::stod(t[3]), 0.0);
  EXPECT_LT(std::stod(t[5]), 1e-9);  // max position error of the estimate (m)
  // The wall times are in the run's record.
  EXPECT_NE(read(dir_ / "e" / "journal.jsonl").find("\"mean_fk_us\""), std::string::npos);
}

}  // namespace
