// Internals of the study runner shared by its files: study_spec.cpp (spec, axes, logged runs),
// study_journal.cpp, study_runner.cpp (one process), study_mpi.cpp (ranks of an MPI job),
// study_shards.cpp (shards, merge), study_schedule.cpp (the hand-out order), study_provenance.cpp
// and study_interrupt.cpp (Ctrl-C). Not part of the public API.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "cdpr/studies/study.hpp"

namespace cdpr::study::detail {

/// A run's cost in RK4-step units, estimated from its scenario JSON (steps x the plant's,
/// method's and estimator's relative cost per step): only the hand-out order uses it.
double estimated_run_cost(const nlohmann::json& scenario);

/// Sorts run ids by estimated cost, longest first (ties in id order): the hand-out order of
/// the runs of one process and of an MPI job's master (study_schedule.cpp).
void order_longest_first(const Spec& spec, std::vector<std::size_t>& ids);

/// The journal's first line: the spec's hash and its input files by content (Spec::inputs), as
/// {"spec_hash": ..., "inputs": [{"path", "resolved", "sha256"}, ...]}.
nlohmann::json journal_header(const Spec& spec);

/// Reads a journal without touching it: the records by run id and how many bytes form whole
/// lines. An unterminated last line (a write cut by a crash) is left out. Throws when the header
/// names another spec hash or other input files than `header` (naming the files that changed),
/// and on any complete line that is not a valid record of the spec (bad JSON, a field of the
/// wrong type, a run id outside the spec or recorded twice, a second header), naming the file,
/// the line and the field; a journal that is no regular file is refused too.
std::map<std::size_t, nlohmann::json> read_journal(const std::string& path,
                                                   const nlohmann::json& header,
                                                   std::size_t* good_bytes = nullptr,
                                                   bool* has_header = nullptr);

/// What repair_journal did: records kept, lines dropped (corrupt ones and a torn last line) and
/// the 1-based numbers of the corrupt ones.
struct JournalRepair {
  std::size_t kept = 0, dropped = 0;
  std::vector<std::size_t> dropped_lines;
  std::vector<std::string> dropped_why;  ///< per dropped line, why it was no valid record
};

/// Rewrites the journal at `path` atomically with the spec's header and every valid record, in
/// order, when it has lines to drop; leaves it untouched otherwise. Throws when the header
/// names another spec hash or other inputs (that is --fresh's job, not a repair).
JournalRepair repair_journal(const std::string& path, const nlohmann::json& header);

/// One journal line per finished run. The journal is append-only; each line is complete JSON
/// followed by '\n' and fsync'd before the next run is reported, so a crash loses at most the
/// runs in flight, never a finished one. Not thread-safe: callers serialise append().
class Journal {
 public:
  /// `header`: journal_header(spec).
  Journal(const std::string& path, const nlohmann::json& header, bool fresh);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  /// Writes one line; with `sync` (the default) also fsyncs, else the caller calls sync()
  /// (group commit: the MPI master syncs once per batch of messages).
  void append(const nlohmann::json& record, bool sync = true);
  void sync();
  const std::map<std::size_t, nlohmann::json>& records() const { return records_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::size_t size_ = 0;  // bytes of whole lines written
  bool broken_ = false;   // a write failed: no more lines (they would follow a torn one)
  std::map<std::size_t, nlohmann::json> records_;
};

/// An exclusive lock on a study folder (flock on DIR/.lock, which holds the holder's pid and
/// host), held while the object lives; the kernel drops it when the process ends, however it
/// ends. Throws, naming the folder and the holder, when another process holds it.
class FolderLock {
 public:
  explicit FolderLock(const std::string& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

/// Removes the files `*.tmp.<pid>` (write_file_atomic's temporaries) in `dir` and `dir`/logs
/// whose pid is not a live process on this host: left by a kill mid-write. Call it holding the
/// folder's lock. Returns the names removed.
std::vector<std::string> remove_orphan_temporaries(const std::string& dir);

/// The runs that keep a time-series log (spec "logs").
std::set<std::size_t> logged_runs(const Spec& spec);

/// The status of a run whose outputs could not be written (WriteError: disk full, ...). Such a
/// record is never journaled: the run is redone by the next invocation.
inline constexpr const char* kIoFailed = "io_failed";
/// The status of a run stopped by the interrupt flag: never journaled, the resume redoes it.
inline constexpr const char* kCancelled = "cancelled";

/// Simulates one run and returns its journal record; never throws (a failure is a record with
/// status "failed", a failed write one with status kIoFailed). Writes
/// out_dir/logs/run_<id>.csv when `log` is set.
nlohmann::json execute_run(const Spec& spec, const Run& run, bool log, const std::string& out_dir);
bool io_failed(const nlohmann::json& record);
/// "run <id>: <file>: <error>; ..." for an io_failed record.
std::string io_failure_message(const nlohmann::json& record);
/// remove_orphan_temporaries(dir), with a note on stderr naming what it removed.
void note_orphans(const std::string& study_name, const std::string& dir);

/// Whether run `id` belongs to shard k of n (n <= 0: no sharding): id % n == k - 1.
bool in_shard(std::size_t id, long k, long n);

/// The manifest's record of what made the outputs: study name, spec file, hash and text, git
/// commit, library and compiler versions.
nlohmann::json provenance(const Spec& spec);
/// DIR/inputs/: a copy of every input file of the spec, base.json (the spec's base scenario with
/// its file names pointing at the copies) and inputs.json (path, resolved, sha256, copy), so that
/// the folder plots without the files it was made from.
void write_inputs(const Spec& spec, const std::string& out);

/// While one lives, SIGINT (Ctrl-C), SIGTERM and SIGHUP set the interrupted() flag instead of
/// ending the process, and a second such signal exits at once (study_interrupt.cpp); it clears
/// the flag when made and restores the previous handlers when destroyed. The flag stays
/// readable afterwards (exit status 130).
class SigintScope {
 public:
  SigintScope();
  ~SigintScope();
  SigintScope(const SigintScope&) = delete;
  SigintScope& operator=(const SigintScope&) = delete;

 private:
  void (*old_[3])(int) = {nullptr, nullptr, nullptr};
};
bool interrupted();
/// The flag itself, for Simulator::run's cancellation: a run in flight stops within a step.
const std::atomic<bool>* interrupt_flag();
/// Sets the flag, as Ctrl-C would: the runner stops handing out runs (after a journal error).
void interrupt();

/// Called on rank 0 after each record is journaled: (runs done so far in this invocation).
using ProgressFn = std::function<void(std::size_t)>;

/// Rank 0 of an MPI job: hands out `pending` run ids one at a time to the workers on request,
/// runs some itself with `threads` OpenMP threads, journals every record. Returns the number of
/// runs done in this invocation; `threads_total` receives the compute threads over all ranks.
std::size_t mpi_master(const Spec& spec, const std::vector<std::size_t>& pending,
                       const std::set<std::size_t>& logged, const std::string& out_dir, int threads,
                       Journal& journal, const ProgressFn& progress, int* threads_total);

/// Ranks > 0: request run ids from rank 0, run them with `threads` OpenMP threads, send back
/// the records, until rank 0 says there is no more work.
void mpi_worker(const Spec& spec, const std::set<std::size_t>& logged, const std::string& out_dir,
                int threads);

}  // namespace cdpr::study::detail
