// Progress on stderr of a long computation, drawn for whoever reads it. On a terminal: a bar
// redrawn in place ("\r"), at most four times a second. Otherwise (a log file, a pipe): whole
// lines, one at every tenth of the work and at least every 30 s, never "\r", and nothing in the
// first 2 s, so that a short run leaves its log (and an error's first line) untouched.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>

namespace cdpr {

class Progress {
 public:
  /// `label` starts every line ("simulate", "workspace"); `terminal` unset: whether `out` is a
  /// terminal (isatty). Tests inject it.
  explicit Progress(std::string label, std::FILE* out = stderr,
                    std::optional<bool> terminal = std::nullopt);
  /// Ends a bar left open (an exception ended the work early).
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// `fraction` of the work done (clamped to [0, 1]), `detail` after the percentage
  /// ("t = 1.2 s of 4 s"); the time is the steady clock's since construction.
  void update(double fraction, const std::string& detail = "");
  /// The same at a given elapsed time (s), for tests.
  void update_at(double fraction, double elapsed_s, const std::string& detail = "");
  /// The work ended, at `fraction` (1: done; less: interrupted): a bar is drawn there and its
  /// line ended; a log gets a last line if it got any (or the run took the 2 s grace).
  void finish(const std::string& detail = "", double fraction = 1.0);
  void finish_at(double elapsed_s, const std::string& detail = "", double fraction = 1.0);

  /// Erases a bar from its line (before the command prints a line of its own on the same
  /// terminal); the next update draws it again.
  void clear();

  bool terminal() const { return terminal_; }

  /// Seconds of a log's silence at the start, between its lines at most, and a bar's redraws.
  static constexpr double kLogGrace_s = 2.0, kLogEvery_s = 30.0, kBarEvery_s = 0.25;

 private:
  double elapsed() const;
  void draw(double fraction, const std::string& detail);

  std::string label_;
  std::FILE* out_;
  bool terminal_;
  double start_s_;
  double last_s_ = -1e300;  // last bar redraw or log line
  int last_tenth_ = 0;      // log: the tenths already reported
  bool drawn_ = false;      // something printed (a bar left open, or a log line)
  bool open_ = false;       // a bar line not yet ended
  bool done_ = false;
  std::size_t bar_width_ = 0;  // the last bar's length, to blank a shorter one's tail
};

/// Library loops with no progress argument (workspace scans, fits) report through the progress
/// a command installed for the duration of a call: ProgressScope. report_progress is cheap
/// without one, thread-safe (OpenMP workers call it), and skips a report while another thread
/// draws.
class ProgressScope {
 public:
  explicit ProgressScope(Progress* p);
  ~ProgressScope();
  ProgressScope(const ProgressScope&) = delete;
  ProgressScope& operator=(const ProgressScope&) = delete;

 private:
  Progress* previous_;
};
void report_progress(double done, double total, const std::string& detail = "");

}  // namespace cdpr
