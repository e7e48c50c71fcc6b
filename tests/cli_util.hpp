// Running the built `cdpr` program (CDPR_CLI, defined for every test target) from a test.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

namespace cdpr::test {

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CliResult {
  int code;  ///< exit status (-1: did not exit)
  std::string out, err;
};

/// Runs `cdpr args` in `cwd` (which must exist); `args` goes through the shell, so quote what
/// needs it. stdout and stderr are captured through files in `cwd`.
inline CliResult run_cdpr(const std::string& args, const std::filesystem::path& cwd) {
  const std::filesystem::path out = cwd / "cdpr_stdout.txt", err = cwd / "cdpr_stderr.txt";
  const std::string cmd = "cd '" + cwd.string() + "' && '" + CDPR_CLI + "' " + args + " >'" +
                          out.string() + "' 2>'" + err.string() + "'";
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, read_file(out), read_file(err)};
}

/// Writes, to `path`, the small study `name` the study, shard and study-folder tests share: short
/// helix runs on the KNTU robot over the JSON array `axes`, the first two integrated runs logged
/// (about 200 kB each).
inline void write_small_study(const std::filesystem::path& path, const std::string& axes,
                              const std::string& name = "small") {
  std::ofstream(path) << R"({"name": ")" << name << R"(",
      "base": {"robot": ")"
                      << CDPR_SOURCE_DIR << R"(/studies/robots/kntu_cdrpm.json",
               "trajectory": {"type": "helix", "duration_s": 0.3, "radius_m": 0.05},
               "plant": {"cable_model": "inertial"},
               "simulator": {"dt_s": 5e-5, "t_end_s": 0.35}},
      "axes": )" << axes
                      << R"(,
      "logs": {"controllers": ["integrated"], "max_runs": 2}})";
}

/// `<temp>/<name>_<pid>`: a per-process path, so that two builds' test suites (or two ctest
/// runs) on one machine never share, and delete, each other's folders.
inline std::filesystem::path process_temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

/// A fixture with a fresh folder per test, `<temp>/<prefix><test name>_<pid>`, removed afterwards.
class TempDirTest : public ::testing::Test {
 protected:
  explicit TempDirTest(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override {
    dir_ = process_temp_path(prefix_ +
                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace cdpr::test
