#include "progress.hpp"

#include <cstdio>

namespace cdpr::study::progress {

void bar(std::size_t done, std::size_t total, double elapsed_s, std::size_t done_here) {
  const int width = 30;
  const int fill = total ? static_cast<int>(width * done / total) : width;
  const double eta =
      done_here ? elapsed_s / static_cast<double>(done_here) * static_cast<double>(total - done)
                : 0.0;
  std::fprintf(stderr, "\r[%.*s%.*s] %zu/%zu runs, %.0f s elapsed, ETA %.0f s   ", fill,
               "##############################", width - fill, "..............................",
               done, total, elapsed_s, eta);
}

void end_bar() { std::fprintf(stderr, "\n"); }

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
