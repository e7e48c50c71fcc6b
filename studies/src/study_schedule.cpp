// The order in which a study hands out its runs: longest first. Runs of one study differ in
// cost by 10x or more (a 2e-5 s step against 5e-5 s, catenary cables, an estimator in the
// loop), and with dynamic hand-out in id order a long run drawn last leaves the other threads
// idle at the end. Handing out the longest first (the LPT rule) bounds that tail by the
// shortest runs. The order changes nothing else: each run is journaled by id, and the tables
// are written in id order from the journal.
#include <algorithm>
#include <cmath>
#include <string>

#include "study_internal.hpp"

namespace cdpr::study::detail {

namespace {

double number_at(const nlohmann::json& j, const char* a, const char* b, double fallback) {
  if (!j.is_object() || !j.contains(a) || !j[a].is_object()) return fallback;
  const nlohmann::json& o = j[a];
  return o.contains(b) && o[b].is_number() ? o[b].get<double>() : fallback;
}

std::string string_at(const nlohmann::json& j, const char* a, const char* b) {
  if (!j.is_object() || !j.contains(a) || !j[a].is_object()) return {};
  const nlohmann::json& o = j[a];
  return o.contains(b) && o[b].is_string() ? o[b].get<std::string>() : std::string();
}

}  // namespace

double estimated_run_cost(const nlohmann::json& sc) {
  // RK4 steps: simulated time over the step. Without t_end_s the run lasts the trajectory's
  // duration and a settling tail (docs/MODEL.md §Trajectory); 4.5 s is the default helix's.
  const double dt = number_at(sc, "simulator", "dt_s", 5e-5);
  const double dur = number_at(sc, "trajectory", "duration_s", 4.0);
  const double t_end = number_at(sc, "simulator", "t_end_s", dur + 0.5);
  double cost = t_end / std::max(dt, 1e-9);
  // Relative cost per step, from bench/bench_controller.cpp's plant and step benchmarks: the
  // estimate only orders runs, so a factor of 2 off matters little.
  const std::string cable = string_at(sc, "plant", "cable_model");
  if (cable == "catenary") cost *= 4.0;
  if (cable.find("elastic") != std::string::npos) cost *= 1.5;
  if (string_at(sc, "plant", "drive") == "winch") cost *= 1.3;
  const std::string method = string_at(sc, "controller", "tension_distribution");
  if (method == "max_margin" || method == "min_inf_norm") cost *= 2.0;
  if (sc.contains("simulator") && sc["simulator"].is_object() &&
      sc["simulator"].value("linear_analysis", false))
    cost *= 1.5;
  if (sc.contains("simulator") && sc["simulator"].is_object() &&
      sc["simulator"].contains("control") && sc["simulator"]["control"].is_object() &&
      sc["simulator"]["control"].value("estimator", std::string()) == "forward_kinematics")
    cost *= 1.5;
  return std::isfinite(cost) ? cost : 0.0;
}

void order_longest_first(const Spec& spec, std::vector<std::size_t>& ids) {
  std::vector<double> cost(spec.runs.size(), 0.0);
  for (std::size_t id : ids) cost[id] = estimated_run_cost(spec.runs[id].scenario);
  // Stable: equal estimates keep id order, so the hand-out is deterministic.
  std::stable_sort(ids.begin(), ids.end(),
                   [&](std::size_t a, std::size_t b) { return cost[a] > cost[b]; });
}

}  // namespace cdpr::study::detail
