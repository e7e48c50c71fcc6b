// `cdpr study`: run a study spec (parameter sweep) and write its tables.
#include <cstdio>

#include "cli.hpp"
#include "study.hpp"

namespace cdpr::cli {
namespace {

int run_study_cmd(const Args& args) {
  if (args.positional().size() != 1)
    throw std::runtime_error("cdpr study: expected one study spec JSON file (see --help)");
  const study::Spec spec = study::load_spec(args.positional()[0]);
  if (args.flag("list")) {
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
  return study::run_study(spec, opt);
}

const CommandRegistrar reg(
    {"study",
     "run a study spec: a sweep of scenarios, in parallel, resumable",
     "cdpr study SPEC.json [--out DIR] [--threads N] [--fresh] [--list] [--quiet]",
     "The spec schema is documented in studies/src/study.hpp. Outputs go to results/<name>/:\n"
     "runs.csv, norms.{csv,json,md}, ratio_integrated_to_idc.*, claims.* (paper study),\n"
     "REPORT.md, manifest.json, logs/ and journal.jsonl (the resume record).\n"
     "An interrupted study (Ctrl-C) resumes where it stopped when run again.",
     {{"out", "DIR", "output folder (default results/<name>)", ""},
      {"threads", "N", "OpenMP threads, 0 = all cores", "0"},
      {"fresh", "", "discard finished runs and start over", ""},
      {"list", "", "print the expanded runs and exit", ""},
      {"quiet", "", "no progress bar", ""}},
     run_study_cmd});

}  // namespace
}  // namespace cdpr::cli
