// The study runner: the runs not yet journaled, in parallel (OpenMP, or the ranks of an MPI
// job), each journaled as it finishes; then the tables and the manifest.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/io/sim_output.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cdpr/sim/simulator.hpp"
#include "cdpr/studies/study.hpp"
#include "progress.hpp"
#include "study_internal.hpp"
#include "study_tables.hpp"

namespace cdpr::study {

namespace fs = std::filesystem;

namespace detail {

nlohmann::json execute_run(const Spec& spec, const Run& run, bool log, const std::string& out) {
  nlohmann::json rec;
  rec["run_id"] = run.id;
  rec["hash"] = run.hash;
  try {
    Scenario sc = scenario_from_json(run.scenario, spec.file, spec.base_dir);
    if (!log) sc.sim.log_rate_hz = 0;
    // The pre-flight searched the "auto" gains of this very scenario already.
    if (sc.controller.gain_scale_auto && run.id < spec.auto_gain_scales.size())
      sc.controller.gain_scale_auto_known = spec.auto_gain_scales[run.id];
    if (spec.force) sc.sim.max_steps = kMaxStepsForced;
    Simulator sim(sc);
    if (sim.run(interrupt_flag()) == StepStatus::Cancelled)
      return {{"run_id", run.id}, {"status", kCancelled}};
    const SimResult res = sim.take_result();
    rec["metrics"] = metrics_to_json(res);
    rec["status"] = to_string(res.status);
    if (log)
      write_log_csv(res, sc.plant_robot->num_cables(),
                    out + "/logs/run_" + std::to_string(run.id) + ".csv");
  } catch (const WriteError& e) {
    // The run's outputs are not on disk: not a result, and never journaled (see kIoFailed).
    rec = {{"run_id", run.id}, {"status", kIoFailed}, {"error", e.what()}};
  } catch (const std::exception& e) {
    rec["status"] = "failed";
    rec["error"] = e.what();
  }
  return rec;
}

bool io_failed(const nlohmann::json& rec) {
  return rec.value("status", std::string()) == kIoFailed;
}

std::string io_failure_message(const nlohmann::json& rec) {
  return "run " + std::to_string(rec["run_id"].get<std::size_t>()) + ": " +
         rec.value("error", std::string("write failed")) +
         "; the run is not journaled and a rerun redoes it";
}

void note_orphans(const std::string& name, const std::string& dir) {
  const std::vector<std::string> removed = remove_orphan_temporaries(dir);
  if (removed.empty()) return;
  std::string list;
  for (std::size_t k = 0; k < removed.size() && k < 5; ++k) list += (k ? ", " : "") + removed[k];
  if (removed.size() > 5) list += ", ...";
  std::fprintf(
      stderr, "study %s: removed %zu temporary file%s left by a killed process in %s (%s)\n",
      name.c_str(), removed.size(), removed.size() == 1 ? "" : "s", dir.c_str(), list.c_str());
}

}  // namespace detail

int run_study(const Spec& spec, const RunnerOptions& opt) {
  const MpiInfo& mpi = mpi_info();
  const bool sharded = opt.shard_count > 0;
  if (sharded && (opt.shard_index < 1 || opt.shard_index > opt.shard_count))
    throw std::runtime_error("--shard: expected K/N with 1 <= K <= N, got " +
                             std::to_string(opt.shard_index) + "/" +
                             std::to_string(opt.shard_count));
  const std::string base_out = opt.out_dir.empty() ? default_out_dir(spec.name) : opt.out_dir;
  const std::string out =
      sharded ? shard_dir(base_out, opt.shard_index, opt.shard_count) : base_out;
  const int threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  const std::set<std::size_t> logged = detail::logged_runs(spec);

  if (mpi.rank > 0 && opt.repair) return 0;  // rank 0 repairs; no runs to wait for
  if (mpi.rank > 0) {  // an MPI worker: rank 0 owns the journal and the outputs
    if (!logged.empty()) fs::create_directories(out + "/logs");
    detail::mpi_worker(spec, logged, out, threads);
    return 0;
  }

  fs::create_directories(out);
  // One process per folder: a second one would run everything again and interleave journal
  // lines. Taken before the journal is read; the orphans are safe to remove only under it.
  const detail::FolderLock lock(out);
  if (opt.repair) {
    const detail::JournalRepair r =
        detail::repair_journal(out + "/journal.jsonl", detail::journal_header(spec));
    std::string lines;
    for (std::size_t k = 0; k < r.dropped_lines.size(); ++k)
      lines += (k ? ", " : " (line ") + std::to_string(r.dropped_lines[k]);
    if (!lines.empty()) lines += ")";
    std::fprintf(stderr, "study %s: %s/journal.jsonl: kept %zu records, dropped %zu line%s%s\n",
                 spec.name.c_str(), out.c_str(), r.kept, r.dropped, r.dropped == 1 ? "" : "s",
                 lines.c_str());
    // Why each line went: its run (if it had one) is redone by the next invocation.
    for (std::size_t k = 0; k < r.dropped_lines.size(); ++k)
      std::fprintf(stderr, "  line %zu: %s\n", r.dropped_lines[k], r.dropped_why[k].c_str());
    return 0;
  }
  detail::note_orphans(spec.name, out);
  const auto wall0 = std::chrono::steady_clock::now();
  std::vector<std::size_t> slice;  // the run ids this invocation is responsible for
  for (const Run& r : spec.runs)
    if (detail::in_shard(r.id, opt.shard_index, opt.shard_count)) slice.push_back(r.id);
  nlohmann::json shard_manifest;
  if (sharded) {
    const std::string sm = out + "/shard.json";
    if (fs::exists(sm) && !opt.fresh) {
      const nlohmann::json old = read_json_file(sm);
      if (old.value("shard_index", 0L) != opt.shard_index ||
          old.value("shard_count", 0L) != opt.shard_count)
        throw std::runtime_error(sm + ": this folder holds another shard (" +
                                 std::to_string(old.value("shard_index", 0L)) + "/" +
                                 std::to_string(old.value("shard_count", 0L)) +
                                 "); rerun with --fresh to start over");
    }
    shard_manifest = detail::provenance(spec);
    shard_manifest["shard_index"] = opt.shard_index;
    shard_manifest["shard_count"] = opt.shard_count;
    shard_manifest["shard_rule"] = "run_id % shard_count == shard_index - 1";
    shard_manifest["run_ids"] = slice;
    shard_manifest["runs_total"] = slice.size();
    shard_manifest["runs_done"] = 0;
    shard_manifest["complete"] = false;
  }
  detail::Journal journal(out + "/journal.jsonl", detail::journal_header(spec), opt.fresh);
  detail::write_inputs(spec, out);
  if (sharded) write_file_atomic(out + "/shard.json", shard_manifest.dump(2) + "\n");

  std::vector<std::size_t> pending;
  for (std::size_t id : slice) {
    const Run& r = spec.runs[id];
    auto it = journal.records().find(r.id);
    if (it == journal.records().end()) {
      pending.push_back(r.id);
    } else if (it->second.value("hash", std::string()) != r.hash) {
      throw std::runtime_error(out + "/journal.jsonl: run " + std::to_string(r.id) +
                               " was made from a different scenario; rerun with --fresh");
    }
  }
  detail::order_longest_first(spec, pending);  // longest first: the shortest tail (LPT)
  const std::size_t already = slice.size() - pending.size();
  if (opt.progress && already > 0) progress::resuming(spec.name, already, slice.size());
  if (!logged.empty()) fs::create_directories(out + "/logs");

  std::optional<Progress> bar;
  if (opt.progress) bar.emplace("study " + spec.name);
  const auto since_start = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  };
  const auto report = [&](std::size_t done_here) {
    if (bar) progress::bar(*bar, already + done_here, slice.size(), since_start(), done_here);
  };
  std::size_t done_here = 0;
  int threads_total = threads;
  std::string first_error;
  {
    // Ctrl-C, SIGTERM, SIGHUP: the runs in flight are cancelled, the finished ones journaled
    // and tabled; the rest wait for the resume.
    const detail::SigintScope sigint;
    report(0);

    if (mpi.size > 1) {
      done_here =
          detail::mpi_master(spec, pending, logged, out, threads, journal, report, &threads_total);
    } else {
      const long n_pending = static_cast<long>(pending.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
      for (long k = 0; k < n_pending; ++k) {
        if (detail::interrupted()) continue;
        const Run& run = spec.runs[pending[static_cast<std::size_t>(k)]];
        const nlohmann::json rec = detail::execute_run(spec, run, logged.count(run.id) > 0, out);
        // A cancelled run, or one that failed because of the interrupt, is redone on resume.
        if (rec["status"] == detail::kCancelled ||
            (detail::interrupted() && rec["status"] == "failed"))
          continue;
#pragma omp critical(journal)
        {
          try {
            if (detail::io_failed(rec)) throw WriteError(detail::io_failure_message(rec));
            journal.append(rec);
            ++done_here;
            report(done_here);
          } catch (const std::exception& e) {
            // The disk is full or failing: stop handing out runs (the ones in flight finish).
            if (first_error.empty()) first_error = e.what();
            detail::interrupt();
          }
        }
      }
    }
  }
  if (bar) progress::end_bar(*bar, already + done_here, slice.size(), since_start());
  if (!first_error.empty()) throw WriteError(first_error);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  std::size_t done_in_slice = 0;
  for (std::size_t id : slice) done_in_slice += journal.records().count(id);
  const bool complete = done_in_slice == slice.size();
  nlohmann::json manifest = sharded ? shard_manifest : detail::provenance(spec);
  if (!sharded) write_tables(spec, journal.records(), out);
  manifest["threads"] = threads;
  manifest["mpi_ranks"] = mpi.size;
  manifest["threads_total"] = threads_total;
  manifest["runs_total"] = slice.size();
  manifest["runs_done"] = done_in_slice;
  manifest["runs_this_invocation"] = done_here;
  manifest["runs_resumed"] = already;
  manifest["wall_s_this_invocation"] = wall;
  manifest["complete"] = complete;
  write_file_atomic(out + (sharded ? "/shard.json" : "/manifest.json"), manifest.dump(2) + "\n");
  if (opt.progress) {
    progress::finished(spec.name, done_in_slice, slice.size(), out, wall, threads_total, mpi.size);
    if (!sharded) print_bad_runs(spec, journal.records());
  }
  return detail::interrupted() ? 130 : 0;
}

}  // namespace cdpr::study
