// `cdpr setup`: a working scenario for any valid robot (cdpr/sim/setup.hpp, docs/ROBOTS.md).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/registry/registry.hpp"
#include "cdpr/sim/setup.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cli.hpp"

namespace cdpr::cli {
namespace {

struct SetupArgs {
  std::string robot, out, controller = "integrated", trajectory = "helix";
  bool quiet = false;
};

int run_setup(const SetupArgs& a) {
  namespace fs = std::filesystem;
  prepare_output("--out", a.out, OutputKind::File);
  refuse_input_as_output("--out", a.out, a.robot, "robot file");
  if (!controller_registry().find(a.controller))
    throw UsageError("--controller: expected one of " + controller_registry().choices() +
                     ", got \"" + a.controller + "\"");
  const auto t0 = std::chrono::steady_clock::now();
  const RobotModel robot = load_robot(a.robot);
  // The scenario names the robot file relative to its own folder, as the reader resolves it.
  const fs::path out_dir = fs::absolute(a.out).parent_path();
  const std::string rel = fs::relative(fs::absolute(a.robot), out_dir).generic_string();
  SetupOptions opt;
  opt.controller = a.controller;
  opt.trajectory = a.trajectory;
  SetupResult s;
  try {
    s = setup_scenario(robot, rel, out_dir.string(), opt);
  } catch (const ConfigError& e) {
    throw ConfigError(a.robot + ": " + e.what());  // "setup: no helix ... fits": whose robot
  }
  write_file_atomic(a.out, s.scenario.dump(2) + "\n");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!a.quiet) {
    std::printf(
        "%s: %s r = %.4g m, T = %.4g s%s; dt_s = %.1e s (RK4 limit %.3g s); K_pw = "
        "[%.4g, %.4g], K_pj = %.4g\n",
        robot.name().c_str(), a.trajectory.c_str(), s.radius_m, s.duration_s,
        s.shrinks ? (" (shrunk " + std::to_string(s.shrinks) + "x to fit)").c_str() : "", s.dt_s,
        s.rk4_max_step_s, s.Kpw(0), s.Kpw(3), s.Kpj);
    std::printf("wrote %s (%.2f s)\n", a.out.c_str(), wall);
  }
  return 0;
}

Action configure(CLI::App& app) {
  auto a = std::make_shared<SetupArgs>();
  app.add_option("ROBOT.json", a->robot, "robot file")->required()->check(CLI::ExistingFile);
  app.add_option("--out", a->out, "scenario file to write")->required()->type_name("FILE");
  app.add_option("--controller", a->controller, "controller.type (default integrated)")
      ->type_name("NAME");
  app.add_option("--trajectory", a->trajectory, "the path (default helix)")
      ->type_name("NAME")
      ->check(one_of({"helix", "hold", "point_to_point"}));
  app.add_flag("--quiet", a->quiet, "print nothing");
  return [a] { return run_setup(*a); };
}

const CommandRegistrar reg(
    {"setup", "write a working scenario for a robot (scaled gains, stable step, feasible path)",
     "cdpr setup ROBOT.json --out SCENARIO.json [--controller NAME] "
     "[--trajectory helix|hold|point_to_point]",
     "Gains: the paper's, scaled to the robot's mass and inertia so that the closed loop has\n"
     "the paper robot's natural frequencies and damping (docs/ROBOTS.md). Path: r = h = 0.4 x\n"
     "the smallest frame half size from home, T = 4 s sqrt(r / 0.2 m), shrunk by 0.8 until the\n"
     "path enlarged by 1.25 is wrench-feasible at 100 Hz. Step: 0.8 x the largest stable RK4\n"
     "step of the linearised loop, at most 5e-5 s, one digit. The file's \"rules\" object gives\n"
     "the rule behind each number.",
     configure});

}  // namespace
}  // namespace cdpr::cli
