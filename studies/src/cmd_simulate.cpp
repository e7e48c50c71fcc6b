// `cdpr simulate`: one closed-loop run from a scenario JSON; writes log.csv and metrics.json.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/io/sim_output.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cli.hpp"
#include "study_preflight.hpp"

namespace cdpr::cli {
namespace {

struct SimulateArgs {
  std::string scenario;
  std::string out = "results/simulate";
  std::string controller;  ///< empty: the scenario's
  std::string model_out;   ///< non-empty: write the controller's model there as a robot file
  double dt = 0;           ///< 0: the scenario's
  bool no_log = false, quiet = false, force = false, strict = false;
};

int run_simulate(const SimulateArgs& a) {
  // Before any work: a run that cannot write its outputs is refused in milliseconds.
  prepare_output("--out", a.out, OutputKind::Folder);
  if (!a.model_out.empty()) prepare_output("--model-out", a.model_out, OutputKind::File);
  Scenario sc = load_scenario(a.scenario);
  if (!a.controller.empty()) {
    if (!controller_registry().find(a.controller))
      throw UsageError("--controller: expected one of " + controller_registry().choices() +
                       ", got \"" + a.controller + "\"");
    sc.controller.type = a.controller;
  }
  if (a.dt > 0) {
    sc.sim.dt_s = a.dt;
    std::string why;
    if (!sc.sim.validate(&why)) throw UsageError("--dt: " + why);
  }
  if (a.no_log) sc.sim.log_rate_hz = 0;  // no rows kept in memory either
  if (a.force) sc.sim.max_steps = kMaxStepsForced;
  sc.sim.progress = !a.quiet;
  // Pre-flight (cdpr check): a one-line summary; --strict refuses to start on a problem. A run
  // above the step limit is refused by simulate() below, with its own message, first.
  const double end = sc.sim.t_end_s > 0 ? sc.sim.t_end_s : recommended_end_time_s(*sc.trajectory);
  if (end / sc.sim.dt_s <= sc.sim.max_steps) {
    study::RunPreflight pf;
    pf.checks = preflight(sc);
    // On stdout: stderr's first line stays the error of a run that fails.
    std::printf("%s\n", study::preflight_summary({pf}).c_str());
    for (const std::string& p : pf.checks.problems()) std::printf("  - %s\n", p.c_str());
    std::fflush(stdout);
    if (a.strict && !pf.clean())
      throw ConfigError(a.scenario +
                        ": --strict: the run fails the pre-flight checks (cdpr check " +
                        a.scenario + ")");
  }
  SimResult r;
  try {
    r = simulate(sc);
  } catch (const ConfigError& e) {  // e.g. the step limit: name the scenario file
    throw ConfigError(a.scenario + ": " + e.what());
  }
  std::filesystem::create_directories(a.out);
  nlohmann::json metrics = metrics_to_json(r);
  metrics["scenario"] = a.scenario;
  metrics["controller"] = sc.controller.type;
  if (!a.no_log) write_log_csv(r, sc.plant_robot->num_cables(), a.out + "/log.csv");
  write_file_atomic(a.out + "/metrics.json", metrics.dump(2) + "\n");
  // E.g. the anchors perturbed by controller.model.anchor_error_m: a calibration's start.
  if (!a.model_out.empty())
    write_file_atomic(a.model_out, robot_to_json(*sc.controller_robot).dump(2) + "\n");
  // A run that diverges at its first step has no finite sample to average ("none", not
  // "-nan"), and a tension of 1e301 N is written in exponent form, not as 300 digits.
  auto newtons = [](double x) {
    char b[32];
    std::snprintf(b, sizeof b, std::fabs(x) < 1e7 ? "%.2f" : "%.3e", x);
    return std::string(b);
  };
  char rms[32] = "none";
  if (std::isfinite(r.metrics.rms_position_m))
    std::snprintf(rms, sizeof rms, "%.3e m", r.metrics.rms_position_m);
  std::printf(
      "%s: %s (%s), max |e_p| = %.3e m, max |e_R| = %.3e deg, rms |e_p| = %s, "
      "tensions [%s, %s] N, %.2f s wall%s\n",
      sc.controller.type.c_str(), to_string(r.status), to_string(r.stability.cls),
      r.metrics.max_position_m, r.metrics.max_rotation_deg, rms,
      newtons(r.metrics.min_tension_N).c_str(), newtons(r.metrics.max_tension_N).c_str(), r.wall_s,
      r.metrics.td_rate_limit_dropped < 0
          ? ""
          : (", tension rate limit dropped in " + std::to_string(r.metrics.td_rate_limit_dropped) +
             " calls")
                .c_str());
  if (const std::string why = why_in_words(r, sc.sim); !why.empty())
    std::printf("%s\n", why.c_str());
  if (!r.stability.reason.empty())
    std::printf("stability: %s (%s)\n", to_string(r.stability.cls), r.stability.reason.c_str());
  if (std::isfinite(r.spectral_radius))
    std::printf("linear analysis: spectral radius %.6f of the whole loop at %.4g Hz\n",
                r.spectral_radius, sc.sim.rate_hz);
  if (!r.linear_analysis_untrusted.empty())
    std::printf("linear analysis: no spectral radius: the linearisation cannot be trusted, %s\n",
                r.linear_analysis_untrusted.c_str());
  for (const std::string& n : r.linear_analysis_notes)
    std::printf("linear analysis: note: %s\n", n.c_str());
  if (const EstimatorStats& E = r.estimator; E.calls > 0)
    std::printf(
        "estimator: pose error rms %.3e m, %.3e deg, max %.3e m, %.3e deg; FK %.3g us mean, "
        "%.3g us max, %.3g iterations, %ld of %ld failed, %ld inconsistent\n",
        E.rms_position_m, E.rms_rotation_deg, E.max_position_m, E.max_rotation_deg, E.mean_fk_us,
        E.max_fk_us, E.mean_iterations, E.failed, E.calls, E.inconsistent);
  std::printf("wrote %s/metrics.json%s\n", a.out.c_str(), a.no_log ? "" : " and log.csv");
  return r.status == RunStatus::Ok ? 0 : 3;
}

Action configure(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  app.add_option("SCENARIO.json", a->scenario, "scenario file")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", a->out, "output folder")->type_name("DIR");
  app.add_option("--controller", a->controller, "override controller.type")->type_name("NAME");
  app.add_option("--dt", a->dt, "override simulator.dt_s")
      ->type_name("SECONDS")
      ->check(number(Bound::Positive))
      ->default_str("");
  app.add_flag("--no-log", a->no_log, "write only metrics.json");
  app.add_option("--model-out", a->model_out,
                 "also write the controller's model (controller.model applied) as a robot file")
      ->type_name("FILE");
  app.add_flag("--quiet", a->quiet, "no progress on stderr");
  app.add_flag("--strict", a->strict, "refuse to start when the run fails the pre-flight checks");
  app.add_flag("--force", a->force, "allow a run of more than 1e9 steps (up to 1e12)");
  return [a] { return run_simulate(*a); };
}

const CommandRegistrar reg(
    {"simulate", "run one closed-loop simulation from a scenario JSON",
     "cdpr simulate SCENARIO.json [--out DIR] [--controller NAME] [--model-out FILE]",
     "The scenario schema is documented in core/include/cdpr/io/scenario_json.hpp.\n"
     "Writes DIR/log.csv (decimated time series) and DIR/metrics.json.\n"
     "Exit status: 0 ok, 3 the run diverged, 2 bad command line, 1 bad "
     "input.",
     configure});

}  // namespace
}  // namespace cdpr::cli
