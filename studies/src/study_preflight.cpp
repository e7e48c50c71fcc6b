#include "study_preflight.hpp"

#include <exception>

#include "cdpr/io/scenario_json.hpp"

namespace cdpr::study {

std::string preflight_path_key(const nlohmann::json& sc) {
  nlohmann::json k = nlohmann::json::object();
  for (const char* f : {"robot", "trajectory"})
    if (sc.contains(f)) k[f] = sc[f];
  if (sc.contains("simulator") && sc["simulator"].contains("t_end_s"))
    k["t_end_s"] = sc["simulator"]["t_end_s"];
  if (sc.contains("plant") && sc["plant"].contains("cable_model"))
    k["cable_model"] = sc["plant"]["cable_model"];
  return k.dump();
}

std::string preflight_step_key(const nlohmann::json& sc) {
  nlohmann::json k = sc;
  if (k.is_object())
    for (const char* f : {"name", "description", "rules"}) k.erase(f);
  return k.dump();
}

std::vector<RunPreflight> preflight_runs(const Spec& spec) {
  std::vector<RunPreflight> out(spec.runs.size());
  PreflightCache cache;
  const long n = static_cast<long>(spec.runs.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (long r = 0; r < n; ++r) {
    const Run& run = spec.runs[static_cast<std::size_t>(r)];
    RunPreflight& v = out[static_cast<std::size_t>(r)];
    try {
      const Scenario sc = scenario_from_json(run.scenario, spec.file, spec.base_dir);
      v.checks =
          preflight(sc, &cache, preflight_path_key(run.scenario), preflight_step_key(run.scenario));
    } catch (const std::exception& e) {
      v.error = e.what();
    }
  }
  return out;
}

std::string preflight_summary(const std::vector<RunPreflight>& runs) {
  std::size_t workspace = 0, start = 0, step = 0, divergence = 0, errors = 0, clean = 0;
  for (const RunPreflight& r : runs) {
    if (!r.error.empty()) {
      ++errors;
      continue;
    }
    if (r.checks.clean()) ++clean;
    if (!r.checks.path.feasible) ++workspace;
    if (!r.checks.start.feasible) ++start;
    if (!r.checks.step.ok) ++step;
    if (!r.checks.divergence_ok) ++divergence;
  }
  const std::string n = std::to_string(runs.size());
  if (clean == runs.size())
    return "pre-flight: " +
           std::string(runs.size() == 1 ? "the run is" : "all " + n + " runs are") + " clean";
  std::string s = "pre-flight: ";
  bool first = true;
  auto part = [&](std::size_t k, const std::string& what) {
    if (k == 0) return;
    s += first ? std::to_string(k) + " of " + n + (runs.size() == 1 ? " run " : " runs ")
               : ", " + std::to_string(k) + " ";
    s += what;
    first = false;
  };
  part(workspace,
       workspace == 1 ? "leaves the feasible workspace" : "leave the feasible workspace");
  part(start, start == 1 ? "starts at an infeasible pose" : "start at an infeasible pose");
  part(step, step == 1 ? "uses a step above RK4's stable limit or an unstable rate"
                       : "use a step above RK4's stable limit or an unstable rate");
  part(divergence, "with divergence bounds below the initial offset");
  part(errors, "fail to load");
  return s + " (see cdpr check)";
}

}  // namespace cdpr::study
