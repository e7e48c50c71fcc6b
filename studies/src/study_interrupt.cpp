// SIGINT, SIGTERM and SIGHUP during a study (what a terminal and a batch scheduler such as Slurm
// send). The first sets an atomic flag (async-signal-safe): the runner stops handing out runs,
// and the runs in flight see it through Simulator::run's cancellation flag and stop within a
// step; they are not journaled, and the tables and manifest of the finished runs are written.
// A second signal exits at once (128 + its number): the journal stays valid, each line being
// complete and fsync'd, and the next start removes the temporary files of the atomic writes.
#include <unistd.h>

#include <atomic>
#include <csignal>

#include "study_internal.hpp"

namespace cdpr::study::detail {
namespace {

std::atomic<bool> g_interrupted{false};
std::atomic<int> g_signals{0};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free,
              "a signal handler may only touch lock-free atomics");

extern "C" void on_signal(int sig) {
  if (g_signals.fetch_add(1) >= 1) ::_exit(128 + sig);
  g_interrupted = true;
  static const char msg[] =
      "\ncdpr: stopping: the runs in flight are cancelled, the finished ones written (a second "
      "Ctrl-C exits at once)\n";
  const ssize_t n = ::write(2, msg, sizeof msg - 1);
  (void)n;
}

constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGHUP};

}  // namespace

SigintScope::SigintScope() {
  g_interrupted = false;
  g_signals = 0;
  for (int k = 0; k < 3; ++k) old_[k] = std::signal(kSignals[k], on_signal);
}

SigintScope::~SigintScope() {
  for (int k = 0; k < 3; ++k) std::signal(kSignals[k], old_[k]);
}

bool interrupted() { return g_interrupted; }

const std::atomic<bool>* interrupt_flag() { return &g_interrupted; }

void interrupt() { g_interrupted = true; }

}  // namespace cdpr::study::detail
