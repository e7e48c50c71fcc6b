// `cdpr simulate`: one closed-loop run from a scenario JSON; writes log.csv and metrics.json.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/io/sim_output.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cli.hpp"

namespace cdpr::cli {
namespace {

int run_simulate(const Args& args) {
  if (args.positional().size() != 1)
    throw std::runtime_error("cdpr simulate: expected one scenario JSON file (see --help)");
  const std::string path = args.positional()[0];
  Scenario sc = load_scenario(path);
  if (args.has("controller")) {
    sc.controller.type = args.get("controller");
    if (!controller_registry().find(sc.controller.type))
      throw std::runtime_error("--controller: expected one of " + controller_registry().choices() +
                               ", got \"" + sc.controller.type + "\"");
  }
  if (args.has("dt")) sc.sim.dt_s = args.get_double("dt");
  sc.sim.progress = !args.flag("quiet");
  const SimResult r = simulate(sc);
  const std::string out = args.get("out");
  std::filesystem::create_directories(out);
  nlohmann::json metrics = metrics_to_json(r);
  metrics["scenario"] = path;
  metrics["controller"] = sc.controller.type;
  if (!args.flag("no-log")) write_log_csv(r, sc.plant_robot->num_cables(), out + "/log.csv");
  write_file_atomic(out + "/metrics.json", metrics.dump(2) + "\n");
  std::printf(
      "%s: %s, max |e_p| = %.3e m, max |e_R| = %.3e deg, rms |e_p| = %.3e m, "
      "tensions [%.2f, %.2f] N, %.2f s wall\n",
      sc.controller.type.c_str(), to_string(r.status), r.metrics.max_position_m,
      r.metrics.max_rotation_deg, r.metrics.rms_position_m, r.metrics.min_tension_N,
      r.metrics.max_tension_N, r.wall_s);
  std::printf("wrote %s/metrics.json%s\n", out.c_str(), args.flag("no-log") ? "" : " and log.csv");
  return r.status == RunStatus::Ok ? 0 : 3;
}

const CommandRegistrar reg(
    {"simulate",
     "run one closed-loop simulation from a scenario JSON",
     "cdpr simulate SCENARIO.json [--out DIR] [--controller NAME]",
     "The scenario schema is documented in core/include/cdpr/io/scenario_json.hpp.\n"
     "Writes DIR/log.csv (decimated time series) and DIR/metrics.json.\n"
     "Exit status: 0 ok, 3 the run diverged, 1 bad input.",
     {{"out", "DIR", "output folder", "results/simulate"},
      {"controller", "NAME", "override controller.type", ""},
      {"dt", "SECONDS", "override simulator.dt_s", ""},
      {"no-log", "", "write only metrics.json", ""},
      {"quiet", "", "no progress on stderr", ""}},
     run_simulate});

}  // namespace
}  // namespace cdpr::cli
