// `cdpr study`: run a study spec (parameter sweep) and write its tables; on a cluster, under
// mpirun or as scheduler shards that `cdpr study merge` combines.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "cdpr/model/errors.hpp"
#include "cdpr/studies/study.hpp"
#include "cli.hpp"
#include "study_preflight.hpp"

namespace cdpr::cli {
namespace {

long parse_count(const std::string& s, const std::string& what) {
  std::size_t used = 0;
  long v = 0;
  try {
    v = std::stol(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || s.empty())
    throw std::runtime_error("--shard: " + what + ": expected an integer, got \"" + s + "\"");
  return v;
}

// "K/N", or "auto/N": K from the batch system's array index. Slurm: SLURM_ARRAY_TASK_ID
// counted from SLURM_ARRAY_TASK_MIN (so --array=1-N and --array=0-(N-1) both work); else
// PBS_ARRAY_INDEX, SGE_TASK_ID or LSB_JOBINDEX, taken as 1-based.
void parse_shard(const std::string& text, study::RunnerOptions& opt) {
  const auto slash = text.find('/');
  if (slash == std::string::npos)
    throw std::runtime_error("--shard: expected K/N or auto/N, got \"" + text + "\"");
  const std::string k = text.substr(0, slash);
  opt.shard_count = parse_count(text.substr(slash + 1), "N");
  if (opt.shard_count < 1) throw std::runtime_error("--shard: expected N >= 1");
  if (k != "auto") {
    opt.shard_index = parse_count(k, "K");
  } else if (const char* id = std::getenv("SLURM_ARRAY_TASK_ID")) {
    const char* min = std::getenv("SLURM_ARRAY_TASK_MIN");
    opt.shard_index = parse_count(id, "SLURM_ARRAY_TASK_ID") -
                      (min ? parse_count(min, "SLURM_ARRAY_TASK_MIN") : 1) + 1;
  } else {
    const char* idx = nullptr;
    for (const char* v : {"PBS_ARRAY_INDEX", "SGE_TASK_ID", "LSB_JOBINDEX"})
      if (!idx) idx = std::getenv(v);
    if (!idx)
      throw std::runtime_error(
          "--shard auto/N: no array index in the environment (SLURM_ARRAY_TASK_ID, "
          "PBS_ARRAY_INDEX, SGE_TASK_ID or LSB_JOBINDEX); give K/N");
    opt.shard_index = parse_count(idx, "array index");
  }
  if (opt.shard_index < 1 || opt.shard_index > opt.shard_count)
    throw std::runtime_error("--shard: expected 1 <= K <= N, got " +
                             std::to_string(opt.shard_index) + "/" +
                             std::to_string(opt.shard_count));
}

// The syntax of --shard, checked while parsing; K is resolved (and K <= N checked) when the
// study starts, by parse_shard, since K = auto reads the environment.
CLI::Validator shard_check() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const auto slash = s.find('/');
        const auto is_count = [](const std::string& t) {
          return !t.empty() && t.find_first_not_of("0123456789") == std::string::npos;
        };
        if (slash != std::string::npos && is_count(s.substr(slash + 1)) &&
            (s.substr(0, slash) == "auto" || is_count(s.substr(0, slash))))
          return "";
        return "expected K/N or auto/N, got \"" + s + "\"";
      },
      "");
}

struct StudyArgs {
  std::string spec, out, shard;
  int threads = 0;
  bool fresh = false, repair = false, list = false, quiet = false, force = false, strict = false;
  CLI::App* merge = nullptr;
  std::string merge_spec;
  std::vector<std::string> merge_dirs;
};

int study_body(const StudyArgs& a) {
  if (a.merge->parsed()) {
    if (study::mpi_info().rank > 0) return 0;  // merging is one process's job
    const study::Spec spec =
        study::load_spec(a.merge_spec, true, a.force ? SIZE_MAX : study::kMaxStudyRuns);
    const int rc = study::merge_shards(spec, a.merge_dirs, a.out);
    if (!a.quiet)
      std::fprintf(stderr, "study %s: merged %zu runs into %s\n", spec.name.c_str(),
                   spec.runs.size(),
                   (a.out.empty() ? study::default_out_dir(spec.name) : a.out).c_str());
    return rc;
  }
  if (a.spec.empty()) throw UsageError("expected one study spec JSON file");
  // MPI workers skip the per-run check: rank 0 makes it, and aborts the job on an error.
  study::Spec spec = study::load_spec(a.spec, study::mpi_info().rank == 0,
                                      a.force ? SIZE_MAX : study::kMaxStudyRuns);
  spec.force = a.force;
  if (a.list) {
    if (study::mpi_info().rank > 0) return 0;
    for (const auto& r : spec.runs) {
      std::printf("%zu", r.id);
      for (const auto& [k, v] : r.params) std::printf("  %s=%s", k.c_str(), v.dump().c_str());
      std::printf("\n");
    }
    return 0;
  }
  // Pre-flight (cdpr check): a one-line summary; --strict refuses to start on any problem.
  // Rank 0 only; the verdicts go to runs.csv (column preflight).
  if (study::mpi_info().rank == 0 && !a.repair && spec.runs.size() > study::kMaxPreflightRuns) {
    std::printf(
        "study %s: pre-flight: skipped for %zu runs (more than %zu; cdpr check %s runs it)\n",
        spec.name.c_str(), spec.runs.size(), study::kMaxPreflightRuns, a.spec.c_str());
    if (a.strict) throw ConfigError(a.spec + ": --strict: too many runs for the pre-flight check");
  } else if (study::mpi_info().rank == 0 && !a.repair) {
    const std::vector<study::RunPreflight> pf = study::preflight_runs(spec);
    std::size_t bad = 0;
    for (const auto& r : pf) {
      spec.preflight.push_back(r.tag());
      spec.auto_gain_scales.push_back(r.checks.step.auto_gain_scale);
      bad += r.clean() ? 0 : 1;
    }
    // On stdout: stderr's first line stays the error of a study that fails.
    std::printf("study %s: %s\n", spec.name.c_str(), study::preflight_summary(pf).c_str());
    std::fflush(stdout);
    if (a.strict && bad > 0)
      throw ConfigError(a.spec + ": --strict: " + std::to_string(bad) +
                        " runs fail the pre-flight checks (cdpr check " + a.spec + ")");
  }
  study::RunnerOptions opt;
  opt.out_dir = a.out;
  opt.threads = a.threads;
  opt.fresh = a.fresh;
  opt.repair = a.repair;
  opt.progress = !a.quiet;
  if (!a.shard.empty()) parse_shard(a.shard, opt);
  return study::run_study(spec, opt);
}

int run_study_cmd(const StudyArgs& a) {
  const study::MpiInfo mpi = study::mpi_begin();
  if (!mpi.active) return study_body(a);
  // Under MPI an error on any rank ends the whole job loudly (no rank waits for a dead one).
  int rc = 0;
  try {
    rc = study_body(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdpr: error (MPI rank %d of %d): %s\n", mpi.rank, mpi.size, e.what());
    study::mpi_abort(1);
  }
  study::mpi_end();
  return rc;
}

// --out and --quiet belong to both forms, and are accepted before or after "merge".
void add_out_quiet(CLI::App& app, StudyArgs& a) {
  app.add_option("--out", a.out, "output folder (default cdpr-out/<name>)")->type_name("DIR");
  app.add_flag("--quiet", a.quiet, "no progress bar");
}

Action configure(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  app.add_option("SPEC.json", a->spec, "study spec")->check(CLI::ExistingFile);
  add_out_quiet(app, *a);
  app.add_option("--threads", a->threads, "OpenMP threads (per MPI rank), 0 = all cores")
      ->type_name("N")
      ->check(integer(0, 4096));
  app.add_option("--shard", a->shard,
                 "run only the K-th of N slices (K = auto: from the job array index)")
      ->type_name("K/N")
      ->check(shard_check());
  auto* fresh = app.add_flag("--fresh", a->fresh, "discard finished runs and start over");
  app.add_flag("--repair", a->repair,
               "rewrite a journal with corrupt lines, keeping every valid record, and exit")
      ->excludes(fresh);
  app.add_flag("--list", a->list, "print the expanded runs and exit");
  app.add_flag("--strict", a->strict,
               "refuse to start when a run fails the pre-flight checks (cdpr check)");
  app.add_flag("--force", a->force,
               "allow more than 1e7 runs, and runs of more than 1e9 steps (up to 1e12)");

  a->merge = app.add_subcommand("merge", "combine shard folders into the study's outputs");
  describe(*a->merge, "cdpr study merge SPEC.json [SHARD_DIR...] [--out DIR] [--quiet]",
           "Checks the shard folders (default: every DIR/shard-*-of-*) for the spec hash,\n"
           "completeness and duplicate runs, and writes the same outputs as a single process\n"
           "into DIR. See studies/CLUSTER.md.");
  a->merge->add_option("SPEC.json", a->merge_spec, "study spec")
      ->required()
      ->check(CLI::ExistingFile);
  a->merge->add_option("SHARD_DIR", a->merge_dirs, "shard folders");
  add_out_quiet(*a->merge, *a);
  return [a] { return run_study_cmd(*a); };
}

const CommandRegistrar reg(
    {"study",
     "run a study spec: a sweep of scenarios, in parallel, resumable; MPI or shards on clusters",
     "cdpr study SPEC.json [--out DIR] [--threads N] [--shard K/N] [--fresh] [--list] [--quiet]\n"
     "       cdpr study SPEC.json [--out DIR] [--shard K/N] --repair\n"
     "       mpirun -np R cdpr study SPEC.json [--threads N] [options]\n"
     "       cdpr study merge SPEC.json [SHARD_DIR...] [--out DIR]",
     "The spec schema is documented in studies/include/cdpr/studies/study.hpp. "
     "Outputs go to DIR (default cdpr-out/<name>/ in the working directory):\n"
     "runs.csv, norms.{csv,json,md}, ratio_integrated_to_idc.*, claims.* (paper study),\n"
     "REPORT.md, manifest.json, logs/ and journal.jsonl (the resume record).\n"
     "An interrupted study (Ctrl-C) resumes where it stopped when run again.\n\n"
     "One process at a time per folder: DIR/.lock (flock) names the holder, and a second\n"
     "`cdpr study` on the folder fails at once. A run whose outputs cannot be written (disk\n"
     "full, file too large, I/O error) is not journaled: the study stops with exit status 1\n"
     "naming the file, and a rerun redoes it. A corrupt journal line is an error naming the\n"
     "file and line; --repair rewrites the journal keeping every valid record (the dropped\n"
     "runs are redone by the next run). Temporary files of killed processes are removed on\n"
     "start.\n\n"
     "Under mpirun (a build with MPI), rank 0 hands out the runs one at a time, runs some itself\n"
     "and writes every output; each rank runs --threads OpenMP threads (set it to the cores per\n"
     "rank). The spec and DIR must be on a filesystem every rank sees. A rank that dies ends\n"
     "the job; rerunning the same command resumes.\n\n"
     "--shard K/N runs the runs with id % N == K-1 into DIR/shard-K-of-N/ (journal and\n"
     "shard.json, resumable); --shard auto/N takes K from SLURM_ARRAY_TASK_ID (or\n"
     "PBS_ARRAY_INDEX, SGE_TASK_ID, LSB_JOBINDEX). `cdpr study merge SPEC.json` then checks\n"
     "the shard folders (default: every DIR/shard-*-of-*) for the spec hash, completeness and\n"
     "duplicate runs, and writes the same outputs as a single process into DIR.\n"
     "Exit status: 0 ok (diverged runs included), 2 bad command line, 1 bad input, 130\n"
     "interrupted. See studies/CLUSTER.md.",
     configure});

}  // namespace
}  // namespace cdpr::cli
