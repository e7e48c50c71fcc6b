// Studies beyond one process, driven through the `cdpr` program: scheduler shards plus
// `cdpr study merge`, and (when the build has MPI and mpirun exists) `mpirun -np 2`. Each way
// must give byte-identical tables to a single process; merge refuses bad shard sets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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

// Runs `[env] cdpr args` (or `prefix cdpr args`) in `cwd`, so every variant writes to the same
// relative --out path and the tables (which name it) can be compared byte for byte.
Cli run_in(const fs::path& cwd, const std::string& args, const std::string& prefix = "") {
  fs::create_directories(cwd);
  const fs::path err = cwd / "stderr.txt";
  const std::string cmd = "cd '" + cwd.string() + "' && " + prefix + " " + CDPR_CLI + " " + args +
                          " 2>'" + err.string() + "' >/dev/null";
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, read(err)};
}

const char* kTables[] = {"runs.csv",       "norms.csv",     "norms.json",
                         "norms.md",       "REPORT.md",     "ratio_integrated_to_idc.csv",
                         "logs/run_3.csv", "logs/run_4.csv"};

class ShardTest : public cdpr::test::TempDirTest {
 protected:
  ShardTest() : TempDirTest("cdpr_shards_") {}
  void SetUp() override {
    TempDirTest::SetUp();
    spec_ = write_spec(R"([
      {"path": "controller.type", "values": ["idc", "integrated"]},
      {"path": "trajectory.duration_s", "values": [0.2, 0.25, 0.3]}])",
                       "small");
  }

  // 6 short runs (2 controllers x 3 durations), two of them logged.
  fs::path write_spec(const std::string& axes, const std::string& name) {
    const fs::path p = dir_ / (name + ".json");
    cdpr::test::write_small_study(p, axes);
    return p;
  }

  std::string spec() const { return spec_.string(); }

  // The single-process reference in dir_/single/out.
  void run_single() {
    ASSERT_EQ(run_in(dir_ / "single", "study " + spec() + " --quiet --threads 1 --out out").code,
              0);
  }

  // Shards K = 1..3 of 3 in cwd/out/shard-K-of-3.
  void run_shards(const fs::path& cwd) {
    for (int k = 1; k <= 3; ++k)
      ASSERT_EQ(run_in(cwd, "study " + spec() + " --quiet --threads 1 --out out --shard " +
                                std::to_string(k) + "/3")
                    .code,
                0)
          << k;
  }

  void expect_same_tables(const fs::path& a, const fs::path& b) {
    for (const char* f : kTables) {
      const std::string x = read(a / f), y = read(b / f);
      EXPECT_FALSE(x.empty()) << a / f;
      EXPECT_EQ(x, y) << f;
    }
  }

  // Expects `cdpr study merge` to fail with `needle` in its message and to write nothing.
  void expect_merge_fails(const std::string& dirs, const std::string& needle) {
    fs::remove_all(dir_ / "merged");
    const Cli r = run_in(dir_, "study merge " + spec() + " --quiet --out merged " + dirs);
    EXPECT_EQ(r.code, 1) << dirs;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "merged" / "runs.csv")) << dirs;
  }

  fs::path spec_;
};

TEST_F(ShardTest, ThreeShardsAndAMergeGiveTheSingleProcessTables) {
  run_single();
  run_shards(dir_ / "sharded");
  // Each shard folder holds its slice, id % 3 == K - 1, and no tables.
  const std::string s2 = read(dir_ / "sharded/out/shard-2-of-3/shard.json");
  EXPECT_NE(s2.find("\"run_ids\": [\n    1,\n    4\n  ]"), std::string::npos) << s2;
  EXPECT_NE(s2.find("\"complete\": true"), std::string::npos) << s2;
  EXPECT_FALSE(fs::exists(dir_ / "sharded/out/shard-2-of-3/runs.csv"));
  // Merge with the default: every shard-*-of-* folder inside --out.
  const Cli m = run_in(dir_ / "sharded", "study merge " + spec() + " --quiet --out out");
  ASSERT_EQ(m.code, 0) << m.err;
  expect_same_tables(dir_ / "single/out", dir_ / "sharded/out");
  // The merged journal: a header and the 6 records (they hold wall times, so not bytes).
  const std::string j = read(dir_ / "sharded/out/journal.jsonl");
  EXPECT_EQ(std::count(j.begin(), j.end(), '\n'), 7);
  // The merged folder is a finished study: running it again runs nothing.
  ASSERT_EQ(run_in(dir_ / "sharded", "study " + spec() + " --quiet --out out").code, 0);
  EXPECT_NE(read(dir_ / "sharded/out/manifest.json").find("\"runs_this_invocation\": 0"),
            std::string::npos);
}

TEST_F(ShardTest, ShardsResumeAndTakeTheIndexFromASlurmArray) {
  // --array=0-2: task 0 is shard 1.
  ASSERT_EQ(run_in(dir_, "study " + spec() + " --quiet --out out --shard auto/3",
                   "SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_TASK_MIN=0")
                .code,
            0);
  const std::string s1 = read(dir_ / "out/shard-1-of-3/shard.json");
  EXPECT_NE(s1.find("\"run_ids\": [\n    0,\n    3\n  ]"), std::string::npos) << s1;
  // A second run of the same shard has nothing left to do.
  ASSERT_EQ(run_in(dir_, "study " + spec() + " --quiet --out out --shard 1/3").code, 0);
  EXPECT_NE(read(dir_ / "out/shard-1-of-3/shard.json").find("\"runs_this_invocation\": 0"),
            std::string::npos);
  const Cli bad = run_in(dir_, "study " + spec() + " --quiet --out out --shard 4/3");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("--shard: expected 1 <= K <= N, got 4/3"), std::string::npos) << bad.err;
  const Cli none = run_in(dir_, "study " + spec() + " --quiet --out out --shard auto/3",
                          "env -u SLURM_ARRAY_TASK_ID -u PBS_ARRAY_INDEX -u SGE_TASK_ID -u "
                          "LSB_JOBINDEX");
  EXPECT_EQ(none.code, 1);
  EXPECT_NE(none.err.find("no array index in the environment"), std::string::npos) << none.err;
}

TEST_F(ShardTest, MergeRefusesMismatchedIncompleteAndDuplicateShards) {
  run_shards(dir_);
  const std::string s1 = "out/shard-1-of-3", s2 = "out/shard-2-of-3", s3 = "out/shard-3-of-3";
  // The complete set merges (so each refusal below is due to its own defect).
  const Cli ok =
      run_in(dir_, "study merge " + spec() + " --quiet --out merged " + s1 + " " + s2 + " " + s3);
  ASSERT_EQ(ok.code, 0) << ok.err;

  expect_merge_fails(s1 + " " + s3, "missing shard(s) 2 of 3");
  expect_merge_fails(s1 + " " + s2 + " " + s3 + " out", "out: not a shard folder");

  // A shard of another split.
  ASSERT_EQ(run_in(dir_, "study " + spec() + " --quiet --out other --shard 1/2").code, 0);
  expect_merge_fails(s1 + " " + s2 + " other/shard-1-of-2",
                     "other/shard-1-of-2: shard 1/2 does not match " + s1);

  // A shard of another spec (the name is the same, the axes are not).
  const fs::path spec_b =
      write_spec(R"([{"path": "controller.type", "values": ["idc", "integrated"]}])", "b");
  ASSERT_EQ(run_in(dir_, "study " + spec_b.string() + " --quiet --out b --shard 3/3").code, 0);
  expect_merge_fails(s1 + " " + s2 + " b/shard-3-of-3", "b/shard-3-of-3: shard of another spec");

  // The same shard twice.
  fs::copy(dir_ / s2, dir_ / "copy_of_2", fs::copy_options::recursive);
  expect_merge_fails(s1 + " " + s2 + " copy_of_2 " + s3, "copy_of_2: duplicate shard 2/3, also in");

  // A run present in two shards.
  std::string j1 = read(dir_ / s1 / "journal.jsonl");
  const std::string rec0 =
      j1.substr(j1.find('\n') + 1, j1.find('\n', j1.find('\n') + 1) - j1.find('\n'));
  std::ofstream(dir_ / "copy_of_2/journal.jsonl", std::ios::app) << rec0;
  fs::remove_all(dir_ / s2);
  fs::rename(dir_ / "copy_of_2", dir_ / s2);
  expect_merge_fails(s1 + " " + s2 + " " + s3, s2 + ": duplicate run 0, also in " + s1);

  // An incomplete shard (its second run lost): header and one record kept.
  std::istringstream lines(read(dir_ / s3 / "journal.jsonl"));
  std::string h, r;
  std::getline(lines, h);
  std::getline(lines, r);
  std::ofstream(dir_ / s3 / "journal.jsonl", std::ios::trunc) << h << "\n" << r << "\n";
  expect_merge_fails(s1 + " " + s3, s3 + ": shard 3/3 is incomplete: 1 run(s) missing (5)");
}

#ifdef CDPR_MPIEXEC
// Open MPI in a container runs as root; these are the flags and variables it then needs.
const std::string kMpirun =
    std::string("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ") + CDPR_MPIEXEC +
    " --allow-run-as-root --oversubscribe -np 2";

TEST_F(ShardTest, MpiTwoRanksGiveTheSingleProcessTables) {
  run_single();
  const Cli r = run_in(dir_ / "mpi", "study " + spec() + " --quiet --threads 1 --out out", kMpirun);
  ASSERT_EQ(r.code, 0) << r.err;
  expect_same_tables(dir_ / "single/out", dir_ / "mpi/out");
  const std::string m = read(dir_ / "mpi/out/manifest.json");
  EXPECT_NE(m.find("\"mpi_ranks\": 2"), std::string::npos) << m;  // really ran under MPI
  EXPECT_NE(m.find("\"threads_total\": 2"), std::string::npos) << m;
  EXPECT_NE(m.find("\"runs_this_invocation\": 6"), std::string::npos) << m;
}

TEST_F(ShardTest, MpiARankThatDiesFailsTheJobAndARerunResumes) {
  run_single();
  // Rank 1 kills itself when its first reply from rank 0 arrives.
  const Cli dead =
      run_in(dir_ / "mpi", "study " + spec() + " --quiet --threads 1 --out out",
             "CDPR_STUDY_TEST_KILL_RANK=1 " + kMpirun + " -x CDPR_STUDY_TEST_KILL_RANK");
  EXPECT_NE(dead.code, 0) << dead.err;
  EXPECT_FALSE(fs::exists(dir_ / "mpi/out/runs.csv"));  // no tables from a failed job
  const std::string before = read(dir_ / "mpi/out/journal.jsonl");
  // Finished runs: whole lines (a line cut by the kill does not count; the resume drops it).
  std::size_t finished = 0;
  for (std::size_t p = 0, nl; (nl = before.find('\n', p)) != std::string::npos; p = nl + 1)
    finished += before.substr(p, nl - p).find("\"run_id\":") != std::string::npos ? 1 : 0;
  const Cli again =
      run_in(dir_ / "mpi", "study " + spec() + " --quiet --threads 1 --out out", kMpirun);
  ASSERT_EQ(again.code, 0) << again.err;
  expect_same_tables(dir_ / "single/out", dir_ / "mpi/out");
  const std::string m = read(dir_ / "mpi/out/manifest.json");
  EXPECT_NE(m.find("\"runs_resumed\": " + std::to_string(finished)), std::string::npos) << m;
  const std::string j = read(dir_ / "mpi/out/journal.jsonl");
  for (int id = 0; id < 6; ++id) {
    const std::string key = "\"run_id\":" + std::to_string(id) + ",";
    const auto first = j.find(key);
    ASSERT_NE(first, std::string::npos) << id;
    EXPECT_EQ(j.find(key, first + 1), std::string::npos) << id;
  }
}
#endif

}  // namespace
