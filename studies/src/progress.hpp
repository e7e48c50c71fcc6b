// What a study prints on stderr while it runs: the progress bar and its log lines.
#pragma once

#include <cstddef>
#include <string>

#include "cdpr/io/progress.hpp"

namespace cdpr::study::progress {

/// The bar (cdpr::Progress: in place on a terminal, whole lines in a log): done of total runs,
/// elapsed time and an ETA from the `done_here` runs of this invocation (resumed runs took no
/// time now).
void bar(Progress& p, std::size_t done, std::size_t total, double elapsed_s, std::size_t done_here);
/// Ends the bar's line.
void end_bar(Progress& p, std::size_t done, std::size_t total, double elapsed_s);
void resuming(const std::string& study, std::size_t already, std::size_t total);
void finished(const std::string& study, std::size_t done, std::size_t total,
              const std::string& out_dir, double wall_s, int threads_total, int mpi_ranks);

}  // namespace cdpr::study::progress
