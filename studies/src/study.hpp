// The study runner: a study spec (JSON) expands into runs (scenarios), which execute in
// parallel with OpenMP and are journaled one line per finished run, so an interrupted study
// resumes without redoing, duplicating or losing a run. Tables are rebuilt from the journal in
// run order, so they are byte-identical whatever the thread count.
//
// Spec schema (studies/*.json):
// {
//   "name": "paper",                       // output folder results/<name>/ by default
//   "description": "...",
//   "base": { scenario, see core/include/cdpr/scenario.hpp; paths relative to the spec },
//   "axes": [                              // crossed as a grid, in this order (last fastest)
//     {"path": "controller.type", "values": ["joint", "workspace", "idc", "integrated"]},
//     {"path": "trajectory.duration_s", "linspace": [1, 8, 8]},      // start, stop, count
//     {"path": "simulator.control.rate_hz", "logspace": [3, 6, 7]},  // 10^3 .. 10^6
//     {"path": "trajectory.p0_m", "workspace_samples": {"count": 50, "seed": 1}},
//     {"zip": [ {axis}, {axis} ]}          // zipped: these move together, equal lengths
//   ],
//   "logs": {"controllers": ["integrated"], "max_runs": 8},   // time-series CSVs to keep
//   "claims": "paper"                       // optional: the paper's claims table
// }
// A value may be the string "delete" under {"delete": true} to remove a field (e.g. switch
// simulator.control.mode back to continuous).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace cdpr::study {

struct Axis {
  std::vector<std::string> paths;                   ///< one path, or several for a zip group
  std::vector<std::vector<nlohmann::json>> values;  ///< values[k][j]: path k, position j
  std::size_t size() const { return values.empty() ? 0 : values[0].size(); }
};

struct Run {
  std::size_t id = 0;
  std::vector<std::pair<std::string, nlohmann::json>> params;  ///< axis path -> value
  nlohmann::json scenario;                                     ///< the full scenario
  std::string hash;                                            ///< of `scenario`
};

struct Spec {
  std::string file;  ///< path of the spec
  std::string name;
  nlohmann::json raw;
  std::string hash;  ///< of the canonical spec text
  std::string base_dir;
  std::vector<Axis> axes;
  std::vector<Run> runs;
  std::vector<std::string> log_controllers;
  std::size_t log_max_runs = 8;
  std::string claims;
};

/// Parses and expands a spec, and validates every run's scenario before anything runs.
/// Throws ConfigError naming the spec file and the field.
Spec load_spec(const std::string& path);

struct RunnerOptions {
  std::string out_dir;  ///< default results/<name>
  int threads = 0;      ///< 0: OpenMP default
  bool fresh = false;   ///< discard an existing journal
  bool progress = true;
  long shard_index = -1, shard_count = 0;  ///< reserved for sharding
};

/// Runs what is not yet in the journal and writes all outputs. Returns the process exit code
/// (0: all runs finished, even if some diverged; 130: interrupted).
int run_study(const Spec& spec, const RunnerOptions& options);

/// FNV-1a 64-bit, as 16 hex digits.
std::string hash_text(const std::string& text);

}  // namespace cdpr::study
