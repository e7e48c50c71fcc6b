// A simulation's outputs as files: the log CSV and the metrics JSON.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "cdpr/sim/result.hpp"

namespace cdpr {

/// Log as CSV (t, desired and actual pose, error, lengths, commanded tensions t<i>_N, applied
/// tensions ta<i>_N, clipped (1: some applied tension differs from its command), flags), written
/// atomically (write_file_atomic), so a reader never sees a half-written file.
void write_log_csv(const SimResult& r, int num_cables, const std::string& path);
nlohmann::json metrics_to_json(const SimResult& r);

}  // namespace cdpr
