// A study under SIGINT and SIGTERM (docs/CLI.md, the study paragraphs): the process exits within 2
// s of the signal with status 130, the runs in flight are cancelled and not journaled, and a resume
// finishes the study with tables byte-identical to an uninterrupted one.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "cli_util.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// `cdpr study spec.json --out OUT --threads 2` in `dir`, stdout and stderr to files.
pid_t start_study(const fs::path& dir, const std::string& out) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  if (::chdir(dir.c_str()) != 0) ::_exit(127);
  if (!std::freopen("err.txt", "w", stderr) || !std::freopen("/dev/null", "w", stdout))
    ::_exit(127);
  ::execl(CDPR_CLI, CDPR_CLI, "study", "spec.json", "--out", out.c_str(), "--threads", "2",
          static_cast<char*>(nullptr));
  ::_exit(127);
}

// Four runs of about 2 s each (a 25 s helix at h = 5e-5 s).
void write_spec(const fs::path& dir) {
  std::ofstream(dir / "spec.json") << R"({"name": "signals", "base": {"robot": ")"
                                   << CDPR_SOURCE_DIR << R"(/studies/robots/kntu_cdrpm.json",
      "trajectory": {"type": "helix", "duration_s": 25, "radius_m": 0.05},
      "simulator": {"dt_s": 5e-5, "log_rate_hz": 0}},
      "axes": [{"path": "controller.type", "values": ["joint", "workspace", "idc", "integrated"]}]})";
}

std::size_t lines(const fs::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

class StudySignals : public ::testing::TestWithParam<int> {};

TEST_P(StudySignals, CancelTheRunsInFlightAndResumeToTheSameTables) {
  const int sig = GetParam();
  const fs::path dir = cdpr::test::process_temp_path("study_signal_" + std::to_string(sig));
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_spec(dir);
  const pid_t pid = start_study(dir, "out");
  // Until the first two runs are in flight: the journal's header is written before any run.
  const auto t0 = Clock::now();
  while (lines(dir / "out" / "journal.jsonl") < 1 && Clock::now() - t0 < std::chrono::seconds(20))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_EQ(::kill(pid, sig), 0);
  const auto t_sig = Clock::now();
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  const double took = std::chrono::duration<double>(Clock::now() - t_sig).count();
  EXPECT_LT(took, 2.0) << "the study took " << took << " s to stop";
  ASSERT_TRUE(WIFEXITED(status)) << cdpr::test::read_file(dir / "err.txt");
  EXPECT_EQ(WEXITSTATUS(status), 130) << cdpr::test::read_file(dir / "err.txt");
  // The runs in flight were cancelled, not recorded (a run takes about 2 s, so at most a
  // fast machine's first two finished), and the tables of the finished ones were written.
  EXPECT_LT(lines(dir / "out" / "journal.jsonl"), 4u);
  EXPECT_EQ(cdpr::test::read_file(dir / "out" / "journal.jsonl").find("cancelled"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "out" / "manifest.json"));
  EXPECT_TRUE(fs::exists(dir / "out" / "norms.csv"));

  // The resume runs everything; an uninterrupted study gives the same tables.
  auto r = cdpr::test::run_cdpr("study spec.json --out out --threads 2", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  r = cdpr::test::run_cdpr("study spec.json --out clean --threads 2", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* t : {"norms.csv", "runs.csv", "ratio_integrated_to_idc.csv"})
    EXPECT_EQ(cdpr::test::read_file(dir / "out" / t), cdpr::test::read_file(dir / "clean" / t))
        << t;
  fs::remove_all(dir);
}

std::string signal_name(const ::testing::TestParamInfo<int>& p) {
  return p.param == SIGINT ? "SIGINT" : "SIGTERM";
}
INSTANTIATE_TEST_SUITE_P(Signals, StudySignals, ::testing::Values(SIGINT, SIGTERM), signal_name);

}  // namespace
