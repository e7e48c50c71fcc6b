// `cdpr check`: the pre-flight checks of every run of a scenario or study spec
// (cdpr/sim/preflight.hpp), a verdict per run with hints.
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cdpr/io/json_view.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/studies/study.hpp"
#include "cli.hpp"
#include "study_preflight.hpp"

namespace cdpr::cli {
namespace {

struct CheckArgs {
  std::string file;
  bool quiet = false;  ///< only the problem runs and the summary
};

// A spec has a "base" (and no "robot"); a scenario has a "robot". The file is read as every
// JSON input is (a regular file, the size and depth limits), so a FIFO does not block.
bool is_spec(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  if (j.is_object() && !j.contains("base") && !j.contains("robot"))
    throw ConfigError(
        path + ": neither a scenario (no \"robot\" field) nor a study spec (no \"base\" field)" +
        (j.contains("cables") ? "; it looks like a robot file, which cdpr robot checks" : ""));
  return j.is_object() && j.contains("base") && !j.contains("robot");
}

void print_run(const std::string& label, const study::RunPreflight& r, bool quiet) {
  if (r.clean()) {
    if (!quiet) std::printf("%s: clean\n", label.c_str());
    return;
  }
  if (!r.error.empty()) {
    std::printf("%s: does not load: %s\n", label.c_str(), r.error.c_str());
    return;
  }
  std::printf("%s: %s\n", label.c_str(), r.checks.tag().c_str());
  for (const std::string& p : r.checks.problems()) std::printf("  - %s\n", p.c_str());
  for (const std::string& h : r.checks.hints()) std::printf("    hint: %s\n", h.c_str());
}

int run_check(const CheckArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<study::RunPreflight> runs;
  std::vector<std::string> labels;
  if (is_spec(a.file)) {
    const study::Spec spec = study::load_spec(a.file, true);
    runs = study::preflight_runs(spec);
    for (const study::Run& run : spec.runs) {
      std::string ps;
      for (const auto& [k, v] : run.params) ps += (ps.empty() ? "" : ", ") + k + " = " + v.dump();
      labels.push_back("run " + std::to_string(run.id) + (ps.empty() ? "" : " (" + ps + ")"));
    }
  } else {
    const Scenario sc = load_scenario(a.file);
    study::RunPreflight r;
    r.checks = preflight(sc);
    runs.push_back(r);
    labels.push_back(a.file);
  }
  for (std::size_t i = 0; i < runs.size(); ++i) print_run(labels[i], runs[i], a.quiet);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s (%.2f s)\n", study::preflight_summary(runs).c_str(), wall);
  for (const auto& r : runs)
    if (!r.clean()) return 1;
  return 0;
}

Action configure(CLI::App& app) {
  auto a = std::make_shared<CheckArgs>();
  app.add_option("FILE", a->file, "scenario or study spec")->required()->check(CLI::ExistingFile);
  app.add_flag("--quiet", a->quiet, "print only the runs with a problem and the summary");
  return [a] { return run_check(*a); };
}

const CommandRegistrar reg(
    {"check", "pre-flight checks of every run of a scenario or study spec",
     "cdpr check SCENARIO.json|SPEC.json [--quiet]",
     "Per run: the path is wrench-feasible (exact tension distribution of the reference's\n"
     "wrench at 100 Hz and every waypoint, cable length limits); the start pose holds the\n"
     "platform; the RK4 step is below the continuous loop's largest stable step (sampled\n"
     "control: the rate is stable); the divergence bounds exceed the initial offset.\n"
     "Runs sharing a robot and path share the path check. Exit status: 0 every run clean, 1\n"
     "otherwise.",
     configure});

}  // namespace
}  // namespace cdpr::cli
