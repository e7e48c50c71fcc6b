// Runs every case of tests/hostile/cases_*.cpp: each must end, within seconds and without a
// signal, in its exit status, and the first line of its error must name what was wrong.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>

#include "hostile.hpp"

namespace cdpr::hostile {
namespace {

using cdpr::test::read_file;

std::vector<Case> cases() {
  std::vector<Case> all;
  for (auto area : {json_cases, robot_cases, scenario_cases, study_cases, csv_cases, option_cases,
                    analysis_cases, setup_cases})
    for (Case& c : area()) all.push_back(std::move(c));
  return all;
}

const std::vector<Case>& all_cases() {
  static const std::vector<Case> c = cases();
  return c;
}

class HostileInput : public ::testing::TestWithParam<std::size_t> {
 protected:
  void SetUp() override {
    dir_ = cdpr::test::process_temp_path("cdpr_hostile_" + all_cases()[GetParam()].name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_P(HostileInput, EndsInAClearError) {
  const Case c = all_cases()[GetParam()];
  c.setup(dir_);
  if (HasFatalFailure()) return;
  // The hang guard: `timeout` ends a run after 20 s with status 124.
  const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
  // Under the sanitizers the code runs 3 to 10 times slower: the limits that prove "refused
  // before any heavy work" scale with it.
#ifdef CDPR_SANITIZED
  constexpr double kSlowdown = 6.0;
#else
  constexpr double kSlowdown = 1.0;
#endif
  const std::string cmd = "cd '" + dir_.string() + "' && timeout " +
                          std::to_string(static_cast<int>(20 * kSlowdown)) + " '" + CDPR_CLI +
                          "' " + c.args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string stderr_text = read_file(err);
  ASSERT_TRUE(WIFEXITED(rc)) << c.args;
  const int code = WEXITSTATUS(rc);
  EXPECT_NE(code, 124) << "hang: " << c.args;
  EXPECT_LT(code, 124) << "killed by a signal (status " << code << "): " << c.args << "\n"
                       << stderr_text;  // the shell reports a signal as 128 + n
  EXPECT_EQ(code, c.code) << c.args << "\nstdout: " << read_file(out).substr(0, 500)
                          << "\nstderr: " << stderr_text.substr(0, 2000);
  EXPECT_LT(wall, 10.0 * kSlowdown) << c.args;
  const std::string first = stderr_text.substr(0, stderr_text.find('\n'));
  for (const std::string& e : c.first_line)
    EXPECT_NE(first.find(e), std::string::npos)
        << "the first line of stderr lacks \"" << e << "\" (status " << code
        << "): " << stderr_text.substr(0, 2000);
}

INSTANTIATE_TEST_SUITE_P(Cases, HostileInput, ::testing::Range<std::size_t>(0, all_cases().size()),
                         [](const ::testing::TestParamInfo<std::size_t>& i) {
                           return all_cases()[i.param].name;
                         });

// The unmodified inputs the cases start from are accepted, so each case fails by its one
// hostile part.
TEST(HostileInputLimits, BaselinesAreAccepted) {
  const fs::path d = cdpr::test::process_temp_path("cdpr_hostile_baselines");
  fs::remove_all(d);
  fs::create_directories(d);
  files({{"scen.json", scenario()},
         {"csv.json", scenario({{"trajectory", {{"type", "csv"}, {"path", "traj.csv"}}}})},
         {"traj.csv", traj_csv()},
         {"spec.json", study()}})(d);
  for (const std::string args :
       {"robot robot.json", "simulate scen.json --no-log --quiet --out o",
        "simulate csv.json --no-log --quiet --out o", "study spec.json --list",
        "workspace robot.json --out ws.csv --n 2,2,2 --lo -0.1,-0.1,-0.1 --hi 0.1,0.1,0.1",
        "identify --robot robot.json --excite x.csv --duration 4 --rate 100"}) {
    const cdpr::test::CliResult r = cdpr::test::run_cdpr(args, d);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
  }
  fs::remove_all(d);
}

// The limits are limits, not refusals of ordinary input: 64 levels and brackets inside strings
// and comments pass, so the depth scan counts only structure.
TEST(HostileInputLimits, DepthLimitIsExact) {
  const fs::path d = cdpr::test::process_temp_path("cdpr_hostile_depth_limit");
  fs::remove_all(d);
  fs::create_directories(d);
  fs::copy_file(kRobotFile, d / "robot.json");
  // The spec object is level 1, so the notes may hold 63 nested arrays.
  write(d / "ok.json",
        "{\"name\": \"ok\", \"base\": {\"robot\": \"robot.json\"},\n"
        "// [[[[ a comment\n\"description\": \"" +
            std::string(100, '[') + "\",\n\"report_notes\": " + nested(63) + "}");
  const cdpr::test::CliResult ok = cdpr::test::run_cdpr("study ok.json --list", d);
  EXPECT_EQ(ok.code, 0) << ok.err;
  write(d / "deep.json",
        "{\"name\": \"ok\", \"base\": {\"robot\": \"robot.json\"},\n"
        "\"report_notes\": " +
            nested(64) + "}");
  const cdpr::test::CliResult deep = cdpr::test::run_cdpr("study deep.json --list", d);
  EXPECT_EQ(deep.code, 1) << deep.err;
  EXPECT_NE(deep.err.find("deep.json: line 2"), std::string::npos) << deep.err;
  fs::remove_all(d);
}

// "rate_limited" with a limit no distribution can meet answers without it: metrics.json and the
// summary line count those calls, > 0 for a tight limit and 0 for a loose one.
long rate_limit_drops(double limit_N, std::string* summary) {
  const fs::path d = cdpr::test::process_temp_path("cdpr_hostile_rate_limit");
  fs::remove_all(d);
  fs::create_directories(d);
  files({{"scen.json",
          scenario({{"controller",
                     {{"type", "idc"},
                      {"tension_distribution", "rate_limited"},
                      {"tension_rate_limit_N", limit_N}}},
                    {"simulator",
                     {{"t_end_s", 0.05}, {"initial_offset", {{"position_m", {0.005, 0, 0}}}}}}})}})(
      d);
  const cdpr::test::CliResult r = cdpr::test::run_cdpr("simulate scen.json --no-log --out o", d);
  EXPECT_EQ(r.code, 0) << r.err;
  // The run's summary line, after the pre-flight line.
  const std::size_t at = r.out.find("idc: ");
  *summary = at == std::string::npos ? r.out : r.out.substr(at, r.out.find('\n', at) - at);
  const json m = json::parse(read_file(d / "o" / "metrics.json"));
  fs::remove_all(d);
  EXPECT_TRUE(m.contains("td_rate_limit_dropped")) << m.dump(2);
  return m.value("td_rate_limit_dropped", -1L);
}

TEST(RateLimitedDrops, TightLimitIsCounted) {
  std::string line;
  const long n = rate_limit_drops(1e-3, &line);
  EXPECT_GT(n, 0);
  EXPECT_NE(line.find("tension rate limit dropped in " + std::to_string(n) + " calls"),
            std::string::npos)
      << line;
}

TEST(RateLimitedDrops, LooseLimitDropsNone) {
  std::string line;
  EXPECT_EQ(rate_limit_drops(400.0, &line), 0);
  EXPECT_NE(line.find("tension rate limit dropped in 0 calls"), std::string::npos) << line;
}

}  // namespace
}  // namespace cdpr::hostile
