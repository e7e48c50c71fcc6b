// cdpr: the single command-line entry point. Each studies/src/cmd_*.cpp registers its subcommand
// (see cli.hpp); errors other than command-line ones end here with exit status 1.
#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "cli.hpp"

namespace {

double cpu_seconds() {
  double s = 0.0;
  for (int who : {RUSAGE_SELF, RUSAGE_CHILDREN}) {
    rusage u{};
    if (getrusage(who, &u) == 0)
      s += static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  return s;
}

// With CDPR_PHASE_LOG=FILE in the environment, each invocation appends one line to FILE:
// the command line, wall seconds, CPU seconds (all threads) and the --out value, tab-separated.
// scripts/paper.sh sets it so that scripts/profile_main_job.py can say where the time goes.
void log_phase(int argc, char** argv, double wall_s) {
  const char* path = std::getenv("CDPR_PHASE_LOG");
  if (path == nullptr || *path == '\0') return;
  std::string cmd = "cdpr", out;
  for (int i = 1; i < argc; ++i) {
    cmd += std::string(" ") + argv[i];
    if (std::string(argv[i]) == "--out" && i + 1 < argc) out = argv[i + 1];
  }
  char nums[64];
  std::snprintf(nums, sizeof nums, "\t%.3f\t%.3f\t", wall_s, cpu_seconds());
  const std::string line = cmd + nums + out + "\n";
  // One write of one line with O_APPEND: lines of concurrent invocations do not interleave.
  const int fd = ::open(path, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return;
  if (::write(fd, line.data(), line.size()) < 0) { /* a lost profile line is no error */
  }
  ::close(fd);
}

}  // namespace

int main(int argc, char** argv) {
  const auto t0 = std::chrono::steady_clock::now();
  int rc = 1;
  try {
    rc = cdpr::cli::dispatch(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdpr: error: %s\n", e.what());
    rc = 1;
  }
  log_phase(argc, argv,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return rc;
}
