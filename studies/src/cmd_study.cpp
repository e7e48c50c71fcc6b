// `cdpr study`: run a study spec (parameter sweep) and write its tables; on a cluster, under
// mpirun or as scheduler shards that `cdpr study merge` combines.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cli.hpp"
#include "study.hpp"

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

int study_body(const Args& args) {
  const auto& pos = args.positional();
  if (!pos.empty() && pos[0] == "merge") {
    if (pos.size() < 2)
      throw std::runtime_error(
          "cdpr study merge: expected SPEC.json and the shard folders (see --help)");
    if (study::mpi_info().rank > 0) return 0;  // merging is one process's job
    const study::Spec spec = study::load_spec(pos[1]);
    const std::vector<std::string> dirs(pos.begin() + 2, pos.end());
    const int rc = study::merge_shards(spec, dirs, args.get("out"));
    if (!args.flag("quiet"))
      std::fprintf(stderr, "study %s: merged %zu runs into %s\n", spec.name.c_str(),
                   spec.runs.size(),
                   (args.get("out").empty() ? "results/" + spec.name : args.get("out")).c_str());
    return rc;
  }
  if (pos.size() != 1)
    throw std::runtime_error("cdpr study: expected one study spec JSON file (see --help)");
  // MPI workers skip the per-run check: rank 0 makes it, and aborts the job on an error.
  const study::Spec spec = study::load_spec(pos[0], study::mpi_info().rank == 0);
  if (args.flag("list")) {
    if (study::mpi_info().rank > 0) return 0;
    for (const auto& r : spec.runs) {
      std::printf("%zu", r.id);
      for (const auto& [k, v] : r.params) std::printf("  %s=%s", k.c_str(), v.dump().c_str());
      std::printf("\n");
    }
    return 0;
  }
  study::RunnerOptions opt;
  opt.out_dir = args.get("out");
  opt.threads = static_cast<int>(args.get_long("threads"));
  if (opt.threads < 0) throw std::runtime_error("--threads: expected a count >= 0");
  opt.fresh = args.flag("fresh");
  opt.progress = !args.flag("quiet");
  if (args.has("shard")) parse_shard(args.get("shard"), opt);
  return study::run_study(spec, opt);
}

int run_study_cmd(const Args& args) {
  const study::MpiInfo mpi = study::mpi_begin();
  if (!mpi.active) return study_body(args);
  // Under MPI an error on any rank ends the whole job loudly (no rank waits for a dead one).
  int rc = 0;
  try {
    rc = study_body(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdpr: error (MPI rank %d of %d): %s\n", mpi.rank, mpi.size, e.what());
    study::mpi_abort(1);
  }
  study::mpi_end();
  return rc;
}

const CommandRegistrar reg(
    {"study",
     "run a study spec: a sweep of scenarios, in parallel, resumable; MPI or shards on clusters",
     "cdpr study SPEC.json [--out DIR] [--threads N] [--shard K/N] [--fresh] [--list] [--quiet]\n"
     "       mpirun -np R cdpr study SPEC.json [--threads N] [options]\n"
     "       cdpr study merge SPEC.json [SHARD_DIR...] [--out DIR]",
     "The spec schema is documented in studies/src/study.hpp. Outputs go to results/<name>/:\n"
     "runs.csv, norms.{csv,json,md}, ratio_integrated_to_idc.*, claims.* (paper study),\n"
     "REPORT.md, manifest.json, logs/ and journal.jsonl (the resume record).\n"
     "An interrupted study (Ctrl-C) resumes where it stopped when run again.\n\n"
     "Under mpirun (a build with MPI), rank 0 hands out the runs one at a time, runs some itself\n"
     "and writes every output; each rank runs --threads OpenMP threads (set it to the cores per\n"
     "rank). The spec and DIR must be on a filesystem every rank sees. A rank that dies ends\n"
     "the job; rerunning the same command resumes.\n\n"
     "--shard K/N runs the runs with id % N == K-1 into DIR/shard-K-of-N/ (journal and\n"
     "shard.json, resumable); --shard auto/N takes K from SLURM_ARRAY_TASK_ID (or\n"
     "PBS_ARRAY_INDEX, SGE_TASK_ID, LSB_JOBINDEX). `cdpr study merge SPEC.json` then checks\n"
     "the shard folders (default: every DIR/shard-*-of-*) for the spec hash, completeness and\n"
     "duplicate runs, and writes the same outputs as a single process into DIR.\n"
     "See studies/CLUSTER.md.",
     {{"out", "DIR", "output folder (default results/<name>)", ""},
      {"threads", "N", "OpenMP threads (per MPI rank), 0 = all cores", "0"},
      {"shard", "K/N", "run only the K-th of N slices (K = auto: from the job array index)", ""},
      {"fresh", "", "discard finished runs and start over", ""},
      {"list", "", "print the expanded runs and exit", ""},
      {"quiet", "", "no progress bar", ""}},
     run_study_cmd});

}  // namespace
}  // namespace cdpr::cli
