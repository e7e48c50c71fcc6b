#include "cdpr/io/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace cdpr {
namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::atomic<Progress*> g_current{nullptr};
std::mutex g_draw;

}  // namespace

Progress::Progress(std::string label, std::FILE* out, std::optional<bool> terminal)
    : label_(std::move(label)),
      out_(out),
      terminal_(terminal ? *terminal : ::isatty(::fileno(out)) == 1),
      start_s_(now_s()) {}

Progress::~Progress() {
  if (open_) std::fputc('\n', out_);
}

double Progress::elapsed() const { return now_s() - start_s_; }

void Progress::update(double fraction, const std::string& detail) {
  update_at(fraction, elapsed(), detail);
}

void Progress::finish(const std::string& detail, double fraction) {
  finish_at(elapsed(), detail, fraction);
}

void Progress::draw(double fraction, const std::string& detail) {
  const double pct = 100.0 * fraction;
  if (terminal_) {
    constexpr int kWidth = 30;
    const int fill = static_cast<int>(kWidth * fraction);
    std::string line = "\r" + label_ + ": [" + std::string(static_cast<std::size_t>(fill), '#') +
                       std::string(static_cast<std::size_t>(kWidth - fill), '.') + "] ";
    char buf[16];
    std::snprintf(buf, sizeof buf, "%5.1f%%", pct);
    line += buf;
    if (!detail.empty()) line += " " + detail;
    const std::size_t width = line.size();
    if (width < bar_width_) line += std::string(bar_width_ - width, ' ');
    bar_width_ = width;
    std::fputs(line.c_str(), out_);
    open_ = true;
  } else {
    std::fprintf(out_, "%s: %.1f%%%s%s\n", label_.c_str(), pct, detail.empty() ? "" : " ",
                 detail.c_str());
  }
  std::fflush(out_);
  drawn_ = true;
}

void Progress::clear() {
  if (!open_) return;
  std::fprintf(out_, "\r%s\r", std::string(bar_width_, ' ').c_str());
  std::fflush(out_);
  open_ = false;
  bar_width_ = 0;
  last_s_ = -1e300;
}

void Progress::update_at(double fraction, double elapsed_s, const std::string& detail) {
  if (done_) return;
  fraction = std::clamp(std::isfinite(fraction) ? fraction : 0.0, 0.0, 1.0);
  const double t = start_s_ + elapsed_s;
  if (terminal_) {
    if (t - last_s_ < kBarEvery_s) return;
  } else {
    // The last tenth (100 %) is finish's line.
    const int tenth = std::min(9, static_cast<int>(std::floor(fraction * 10.0 + 1e-9)));
    const bool step = tenth > last_tenth_, stale = t - last_s_ >= kLogEvery_s;
    if (elapsed_s < kLogGrace_s || !(step || stale)) return;
    last_tenth_ = std::max(last_tenth_, tenth);
  }
  last_s_ = t;
  draw(fraction, detail);
}

void Progress::finish_at(double elapsed_s, const std::string& detail, double fraction) {
  if (done_) return;
  done_ = true;
  fraction = std::clamp(std::isfinite(fraction) ? fraction : 0.0, 0.0, 1.0);
  if (terminal_ || drawn_ || elapsed_s >= kLogGrace_s) draw(fraction, detail);
  if (open_) std::fputc('\n', out_);
  open_ = false;
  std::fflush(out_);
}

ProgressScope::ProgressScope(Progress* p) : previous_(g_current.exchange(p)) {}

ProgressScope::~ProgressScope() { g_current.store(previous_); }

void report_progress(double done, double total, const std::string& detail) {
  Progress* p = g_current.load(std::memory_order_relaxed);
  if (!p) return;
  std::unique_lock<std::mutex> lock(g_draw, std::try_to_lock);
  if (!lock.owns_lock()) return;
  p->update(total > 0.0 ? done / total : 1.0, detail);
}

}  // namespace cdpr
