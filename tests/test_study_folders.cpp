// Study folders under stress, through the `cdpr` program: two processes on one folder, a write
// that fails (file size limit: EFBIG, as a full disk gives ENOSPC), a corrupt journal line, the
// temporary files of a killed process.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_util.hpp"

namespace {

namespace fs = std::filesystem;
using cdpr::test::read_file;

// Starts `cdpr args...` (no shell, so the pid is cdpr's) with stderr to `err`; with
// `fsize_limit` > 0, under RLIMIT_FSIZE and with SIGXFSZ ignored, so that a write past the limit
// fails with EFBIG instead of killing the process (both are inherited through exec).
pid_t spawn(const std::vector<std::string>& args, const fs::path& err, rlim_t fsize_limit = 0) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  const int efd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int nfd = ::open("/dev/null", O_WRONLY);
  if (efd < 0 || nfd < 0) ::_exit(127);
  ::dup2(efd, 2);
  ::dup2(nfd, 1);
  if (fsize_limit > 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{fsize_limit, fsize_limit};
    if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) ::_exit(127);
  }
  std::vector<char*> argv;
  std::string prog = CDPR_CLI;
  argv.push_back(prog.data());
  std::vector<std::string> copy = args;
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(CDPR_CLI, argv.data());
  ::_exit(127);
}

int wait_exit(pid_t pid) {
  int st = 0;
  if (::waitpid(pid, &st, 0) != pid) return -2;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

struct Result {
  int code;
  std::string err;
};

class StudyFoldersTest : public cdpr::test::TempDirTest {
 protected:
  StudyFoldersTest() : TempDirTest("cdpr_folders_") {}

  // 2 controllers x `n` durations of a short helix (ids: the idc runs first); the first two
  // integrated runs (ids n, n + 1) keep a log of about 200 kB each.
  fs::path write_spec(int n = 3) {
    std::string durations;
    for (int k = 0; k < n; ++k) durations += (k ? ", " : "") + std::to_string(0.2 + 0.005 * k);
    const fs::path p = dir_ / "small.json";
    cdpr::test::write_small_study(p,
                                  R"([{"path": "controller.type", "values": ["idc", "integrated"]},
        {"path": "trajectory.duration_s", "values": [)" +
                                      durations + "]}]");
    return p;
  }

  Result study(const fs::path& spec, const fs::path& out, std::vector<std::string> extra = {},
               rlim_t fsize_limit = 0) {
    std::vector<std::string> args = {"study", spec.string(), "--quiet",   "--threads",
                                     "1",     "--out",       out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const fs::path err = dir_ / "stderr.txt";
    const int code = wait_exit(spawn(args, err, fsize_limit));
    return {code, read_file(err)};
  }

  static std::vector<std::string> lines(const fs::path& p) {
    std::istringstream in(read_file(p));
    std::vector<std::string> v;
    for (std::string l; std::getline(in, l);) v.push_back(l);
    return v;
  }

  // The files a study writes, identical between two folders that hold the same finished study.
  static void expect_same_outputs(const fs::path& a, const fs::path& b) {
    for (const char* f :
         {"runs.csv", "norms.csv", "norms.json", "norms.md", "ratio_integrated_to_idc.csv",
          "REPORT.md", "logs/run_3.csv", "logs/run_4.csv"}) {
      const std::string x = read_file(a / f), y = read_file(b / f);
      EXPECT_FALSE(x.empty()) << f;
      EXPECT_EQ(x, y) << f;
    }
  }
};

TEST_F(StudyFoldersTest, ASecondProcessIsRefusedWhileTheFirstHoldsTheFolder) {
  const fs::path spec = write_spec(20), out = dir_ / "out";
  const pid_t first =
      spawn({"study", spec.string(), "--quiet", "--threads", "1", "--out", out.string()},
            dir_ / "first_stderr.txt");
  // Once the lock file names the first process it holds the lock; stop it there, so that it
  // holds the lock for as long as the test needs, whatever the machine's speed.
  const std::string me = "pid " + std::to_string(first) + " ";
  bool named = false;
  for (int k = 0; k < 20000 && !named; ++k) {
    named = read_file(out / ".lock").find(me) != std::string::npos;
    if (!named) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ::kill(first, SIGSTOP);
  ASSERT_TRUE(named) << read_file(out / ".lock");
  const Result second = study(spec, out);
  ::kill(first, SIGCONT);
  EXPECT_EQ(second.code, 1);
  EXPECT_NE(second.err.find(out.string() + ": the study folder is in use"), std::string::npos)
      << second.err;
  EXPECT_NE(second.err.find("pid " + std::to_string(first)), std::string::npos) << second.err;
  // The refused process touched nothing: the first finishes alone, each run journaled once.
  ASSERT_EQ(wait_exit(first), 0) << read_file(dir_ / "first_stderr.txt");
  const std::vector<std::string> j = lines(out / "journal.jsonl");
  EXPECT_EQ(j.size(), 41u);  // the header and 40 runs
  EXPECT_EQ(std::count_if(j.begin(), j.end(),
                          [](const std::string& l) { return l.find("spec_hash") != l.npos; }),
            1);
  // The lock went with the first process: a rerun takes it and has nothing left to do.
  const Result again = study(spec, out);
  EXPECT_EQ(again.code, 0) << again.err;
  EXPECT_NE(read_file(out / "manifest.json").find("\"runs_this_invocation\": 0"),
            std::string::npos);
}

TEST_F(StudyFoldersTest, ARunWhoseLogCannotBeWrittenIsRedoneOnTheRerun) {
  const fs::path spec = write_spec(), full = dir_ / "full", part = dir_ / "part";
  ASSERT_EQ(study(spec, full).code, 0);
  // A limit far above the journal and the tables (a few kB) and below a log (tens of kB).
  const rlim_t limit = 32 * 1024;
  ASSERT_GT(fs::file_size(full / "logs/run_3.csv"), 2 * limit);
  ASSERT_LT(fs::file_size(full / "journal.jsonl"), limit / 2);
  const Result failed = study(spec, part, {}, limit);
  EXPECT_EQ(failed.code, 1) << failed.err;
  EXPECT_NE(failed.err.find("run 3: " + (part / "logs/run_3.csv").string()), std::string::npos)
      << failed.err;
  EXPECT_NE(failed.err.find(std::strerror(EFBIG)), std::string::npos) << failed.err;
  // Runs 0 to 2 (no log) finished before it; run 3 is not journaled, neither as done nor as
  // failed, no half log is left, and no run was handed out after it.
  const std::string j = read_file(part / "journal.jsonl");
  for (int id : {0, 1, 2})
    EXPECT_NE(j.find("\"run_id\":" + std::to_string(id) + ","), std::string::npos) << j;
  EXPECT_EQ(j.find("\"run_id\":3,"), std::string::npos) << j;
  EXPECT_EQ(std::count(j.begin(), j.end(), '\n'), 4) << j;
  EXPECT_FALSE(fs::exists(part / "logs/run_3.csv"));
  for (const auto& e : fs::directory_iterator(part / "logs"))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  // Space is back: the rerun redoes run 3 and the rest, and the outputs are a clean run's.
  const Result rerun = study(spec, part);
  ASSERT_EQ(rerun.code, 0) << rerun.err;
  EXPECT_NE(read_file(part / "manifest.json").find("\"runs_this_invocation\": 3"),
            std::string::npos)
      << read_file(part / "manifest.json");
  expect_same_outputs(full, part);
}

TEST_F(StudyFoldersTest, AJournalWriteThatFailsLeavesOnlyWholeLines) {
  const fs::path spec = write_spec(), full = dir_ / "full", part = dir_ / "part";
  ASSERT_EQ(study(spec, full).code, 0);
  const std::vector<std::string> clean = lines(full / "journal.jsonl");
  ASSERT_EQ(clean.size(), 7u);
  // Room for the header, run 0's record and part of run 1's (the first runs have no log).
  const rlim_t limit = clean[0].size() + clean[1].size() + 2 + clean[2].size() / 2;
  const Result failed = study(spec, part, {}, limit);
  EXPECT_EQ(failed.code, 1) << failed.err;
  EXPECT_NE(failed.err.find((part / "journal.jsonl").string() +
                            ": write failed: " + std::strerror(EFBIG)),
            std::string::npos)
      << failed.err;
  // The part-written line was cut off again: the journal is the header and run 0's record,
  // whole lines (its wall time differs from the clean run's, the rest does not).
  const std::string j = read_file(part / "journal.jsonl");
  const std::vector<std::string> got = lines(part / "journal.jsonl");
  ASSERT_EQ(got.size(), 2u) << j;
  EXPECT_EQ(j.back(), '\n');
  EXPECT_EQ(got[0], clean[0]);
  EXPECT_EQ(got[1].substr(0, got[1].find("\"wall_s\"")),
            clean[1].substr(0, clean[1].find("\"wall_s\"")));
  EXPECT_NE(got[1].find("\"run_id\":0,"), std::string::npos);
  const Result rerun = study(spec, part);
  ASSERT_EQ(rerun.code, 0) << rerun.err;
  EXPECT_NE(read_file(part / "manifest.json").find("\"runs_resumed\": 1"), std::string::npos);
  expect_same_outputs(full, part);
}

TEST_F(StudyFoldersTest, ACorruptJournalLineIsAnErrorAndRepairKeepsEveryValidRecord) {
  const fs::path spec = write_spec(), full = dir_ / "full", part = dir_ / "part";
  ASSERT_EQ(study(spec, full).code, 0);
  ASSERT_EQ(study(spec, part).code, 0);
  const std::vector<std::string> orig = lines(part / "journal.jsonl");
  ASSERT_EQ(orig.size(), 7u);  // the header and 6 runs
  // Line 3 garbled (a bad sector, an editor), and a second header after line 5 (what two
  // unlocked processes used to leave).
  std::string text;
  for (std::size_t k = 0; k < orig.size(); ++k) {
    text += (k == 2 ? orig[k].substr(0, orig[k].size() / 2) + "#" : orig[k]) + "\n";
    if (k == 4) text += orig[0] + "\n";
  }
  std::ofstream(part / "journal.jsonl", std::ios::binary | std::ios::trunc) << text;
  const fs::path journal = part / "journal.jsonl";

  const Result refused = study(spec, part);
  EXPECT_EQ(refused.code, 1);
  EXPECT_NE(refused.err.find(journal.string() + ":3: corrupt journal line"), std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("(and 1 more)"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--repair"), std::string::npos) << refused.err;
  EXPECT_EQ(read_file(journal), text);  // untouched

  const Result repaired = study(spec, part, {"--repair"});
  EXPECT_EQ(repaired.code, 0) << repaired.err;
  EXPECT_NE(repaired.err.find("kept 5 records, dropped 2 lines (line 3, 6)"), std::string::npos)
      << repaired.err;
  // Every valid line kept as it was, in order; only the garbled one and the extra header gone.
  const std::vector<std::string> now = lines(journal);
  ASSERT_EQ(now.size(), 6u);
  EXPECT_EQ(now[0], orig[0]);
  for (std::size_t k : {1u, 3u, 4u, 5u}) EXPECT_EQ(now[k - (k > 2)], orig[k]) << k;
  EXPECT_EQ(now[5], orig[6]);

  const Result resumed = study(spec, part);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  const std::string manifest = read_file(part / "manifest.json");
  EXPECT_NE(manifest.find("\"runs_this_invocation\": 1"), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("\"runs_resumed\": 5"), std::string::npos) << manifest;
  expect_same_outputs(full, part);
}

TEST_F(StudyFoldersTest, TemporaryFilesOfDeadProcessesAreRemovedOnStart) {
  const fs::path spec = write_spec(), out = dir_ / "out";
  ASSERT_EQ(study(spec, out).code, 0);
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ASSERT_EQ(wait_exit(dead), 0);  // reaped: no process has this pid now
  const std::string d = std::to_string(dead), alive = std::to_string(::getpid());
  const std::vector<fs::path> orphans = {out / ("runs.csv.tmp." + d),
                                         out / ("logs/run_4.csv.tmp." + d)};
  const std::vector<fs::path> kept = {out / ("norms.csv.tmp." + alive),  // a live writer's
                                      out / "notes.tmp.old", out / "runs.csv.tmp."};
  for (const auto& p : orphans) std::ofstream(p) << "half";
  for (const auto& p : kept) std::ofstream(p) << "mine";
  const Result r = study(spec, out);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const auto& p : orphans) EXPECT_FALSE(fs::exists(p)) << p;
  for (const auto& p : kept) EXPECT_TRUE(fs::exists(p)) << p;
  EXPECT_NE(r.err.find("removed 2 temporary files left by a killed process in " + out.string()),
            std::string::npos)
      << r.err;
}

}  // namespace
