#include "progress.hpp"

#include <cstdio>

namespace cdpr::study::progress {

void bar(Progress& p, std::size_t done, std::size_t total, double elapsed_s,
         std::size_t done_here) {
  const double eta =
      done_here ? elapsed_s / static_cast<double>(done_here) * static_cast<double>(total - done)
                : 0.0;
  char detail[128];
  std::snprintf(detail, sizeof detail, "%zu/%zu runs, %.0f s elapsed, ETA %.0f s", done, total,
                elapsed_s, eta);
  p.update(total ? static_cast<double>(done) / static_cast<double>(total) : 1.0, detail);
}

void end_bar(Progress& p, std::size_t done, std::size_t total, double elapsed_s) {
  char detail[128];
  std::snprintf(detail, sizeof detail, "%zu/%zu runs, %.0f s elapsed", done, total, elapsed_s);
  // Interrupted or stopped by an error: the bar ends where the work did.
  p.finish(detail, total ? static_cast<double>(done) / static_cast<double>(total) : 1.0);
}

void resuming(const std::string& study, std::size_t already, std::size_t total) {
  std::fprintf(stderr, "study %s: resuming, %zu of %zu runs already done\n", study.c_str(), already,
               total);
}

void finished(const std::string& study, std::size_t done, std::size_t total,
              const std::string& out_dir, double wall_s, int threads_total, int mpi_ranks) {
  std::fprintf(stderr, "study %s: %zu/%zu runs in %s (%.2f s this time, %d threads%s)\n",
               study.c_str(), done, total, out_dir.c_str(), wall_s, threads_total,
               mpi_ranks > 1 ? (", " + std::to_string(mpi_ranks) + " MPI ranks").c_str() : "");
}

}  // namespace cdpr::study::progress
