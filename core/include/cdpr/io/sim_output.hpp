// A simulation's outputs as files: the log CSV and the metrics JSON.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "cdpr/sim/options.hpp"
#include "cdpr/sim/result.hpp"

namespace cdpr {

/// Log as CSV (t, desired and actual pose, error, lengths, commanded tensions t<i>_N, applied
/// tensions ta<i>_N, clipped (1: some applied tension differs from its command), flags), written
/// atomically (write_file_atomic), so a reader never sees a half-written file.
void write_log_csv(const SimResult& r, int num_cables, const std::string& path);
nlohmann::json metrics_to_json(const SimResult& r);

/// Why a run ended badly, in words, from its metrics JSON (metrics_to_json, or a study journal
/// record's "metrics"; older records without td_first_infeasible_s are read too) and the
/// divergence bounds it ran with (SimOptions::diverge_position_m, diverge_rotation_rad), e.g.
/// "diverged: the tension distribution was infeasible from t = 2.9 s (8000 steps) and the
/// position error passed 5 cm at t = 3.134 s". A limit cycle gives its stability reason; an
/// ok, stable run gives "".
std::string why_in_words(const nlohmann::json& metrics, double diverge_position_m,
                         double diverge_rotation_rad);
/// The same from a result and the options it ran with.
std::string why_in_words(const SimResult& r, const SimOptions& o);

}  // namespace cdpr
