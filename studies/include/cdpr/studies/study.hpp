// The study runner: a study spec (JSON) expands into runs (scenarios), which execute in
// parallel with OpenMP and are journaled one line per finished run, so an interrupted study
// resumes without redoing, duplicating or losing a run. Tables are rebuilt from the journal in
// run order, so they are byte-identical whatever the thread count.
//
// Spec schema (studies/*.json):
// {
//   "name": "paper",                       // output folder cdpr-out/<name>/ by default;
//                                          // 1..100 of [A-Za-z0-9._-], not starting with '.'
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
// A grid of more than kMaxStudyRuns (1e7) runs is refused unless `cdpr study --force`.
// A value may be the string "delete" under {"delete": true} to remove a field (e.g. switch
// simulator.control.mode back to continuous).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cdpr/io/input_files.hpp"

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
  bool force = false;  ///< runs may take more than 1e9 steps (`cdpr study --force`)
  /// Each run's pre-flight verdict (cdpr check): "clean" or the problems' tags; empty: not
  /// computed yet (runs.csv computes it then, in its last column `preflight`).
  std::vector<std::string> preflight;
  /// Per run, the pre-flight's gain_scale "auto" answer (NaN: none), which the run reuses.
  std::vector<double> auto_gain_scales;
  /// Every file the runs' scenarios read (robots, trajectory CSVs, estimates), by content, in
  /// the order of their resolved paths; filled while load_spec checks the runs (validate).
  /// The journal's header and manifest.json hold them, so an edited input is another study.
  std::vector<InputFile> inputs;
};

/// Parses and expands a spec, and validates every run's scenario before anything runs.
/// Throws ConfigError naming the spec file and the field.
/// validate = false skips the per-run scenario check (the costly part, ~1 ms a run): MPI
/// workers use it, since rank 0 has checked every run before handing any out.
/// A study of more than max_runs runs is refused (default kMaxStudyRuns; `cdpr study --force`
/// lifts it).
constexpr std::size_t kMaxStudyRuns = 10000000;
Spec load_spec(const std::string& path, bool validate = true, std::size_t max_runs = kMaxStudyRuns);

struct RunnerOptions {
  std::string out_dir;  ///< default default_out_dir(name): cdpr-out/<name>
  int threads = 0;      ///< OpenMP threads (per MPI rank); 0: OpenMP default
  bool fresh = false;   ///< discard an existing journal
  /// Only rewrite the journal without its corrupt lines (keeping every valid record), report
  /// what was dropped, and return; the next run resumes.
  bool repair = false;
  bool progress = true;
  /// Scheduler shard: run only the ids with id % shard_count == shard_index - 1, into
  /// <out_dir>/shard-<K>-of-<N>/ (journal.jsonl + shard.json; no tables: `study merge` writes
  /// them). shard_count == 0: no sharding.
  long shard_index = 0, shard_count = 0;
};

/// Runs what is not yet in the journal and writes all outputs. Returns the process exit code
/// (0: all runs finished, even if some diverged; 130: interrupted). Holds the folder's lock
/// (DIR/.lock) throughout and throws if another process holds it. A run whose outputs could not
/// be written (disk full, ...) is not journaled, so a rerun redoes it: the runner stops handing
/// out runs and throws cdpr::WriteError naming the file. Under an MPI job of more
/// than one rank (see mpi_begin), every rank calls this: rank 0 hands out the runs, journals
/// them and writes the outputs; the other ranks compute and return 0.
int run_study(const Spec& spec, const RunnerOptions& options);

/// The output folder of a study without --out: "cdpr-out/<name>", relative to the working
/// directory, so that a study run from a checkout does not write into its tracked results/
/// (the scripts that regenerate results/ pass --out results/<...>).
std::string default_out_dir(const std::string& study_name);

/// The folder of shard K of N inside out_dir: "<out_dir>/shard-K-of-N".
std::string shard_dir(const std::string& out_dir, long k, long n);

/// Combines the shard folders of `spec` into out_dir (default default_out_dir): refuses shards of
/// another spec hash, mixed shard counts, missing shards, incomplete shards and runs present
/// twice, naming the folder and the problem; then writes the merged journal, the tables, the
/// logs and the manifest exactly as a single process would. Empty `shard_dirs`: all
/// out_dir/shard-*-of-* folders. Returns 0.
int merge_shards(const Spec& spec, const std::vector<std::string>& shard_dirs,
                 const std::string& out_dir);

/// MPI (optional build component). mpi_begin() initialises MPI when the program was started by
/// an MPI launcher (mpirun, srun with PMI/PMIx) and the build has MPI; it returns the rank and
/// the size (0 and 1 otherwise). mpi_end() finalises; mpi_abort() ends every rank with a
/// failure. Without MPI in the build these are no-ops (mpi_abort does nothing).
struct MpiInfo {
  int rank = 0, size = 1;
  bool active = false;  ///< MPI_Init was called
};
MpiInfo mpi_begin();
const MpiInfo& mpi_info();
void mpi_end();
[[noreturn]] void mpi_abort(int code);
bool mpi_built();  ///< true when the program was built with MPI

/// FNV-1a 64-bit, as 16 hex digits.
std::string hash_text(const std::string& text);

}  // namespace cdpr::study
