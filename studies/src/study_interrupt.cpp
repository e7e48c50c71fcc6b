// SIGINT during a study. The handler only sets an atomic flag (async-signal-safe); the runner
// polls it between runs.
#include <atomic>
#include <csignal>

#include "study_internal.hpp"

namespace cdpr::study::detail {
namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted = true; }

}  // namespace

SigintScope::SigintScope() {
  g_interrupted = false;
  old_ = std::signal(SIGINT, on_sigint);
}

SigintScope::~SigintScope() { std::signal(SIGINT, old_); }

bool interrupted() { return g_interrupted; }

void interrupt() { g_interrupted = true; }

}  // namespace cdpr::study::detail
