// `cdpr stability`: the linearised sampled-data analysis of a scenario's loop, per controller,
// checked against simulations just below and above the boundary (docs/MODEL.md §Stability).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cdpr/sim/stability.hpp"
#include "cli.hpp"

namespace cdpr::cli {
namespace {

struct StabilityArgs {
  std::string scenario;
  std::vector<std::string> controllers;  ///< empty: the four built-ins of the paper
  std::string out;                       ///< empty: print only
  int poses = 9;
  double bracket = 0.05;  ///< simulate at (1 -+ bracket) x the boundary
  double curve_lo = 300, curve_hi = 1e5;
  int curve_n = 25;
  std::vector<double> map_scales;  ///< with --map: gain scales of the map
  double map_lo = 500, map_hi = 1e5;
  int map_n = 0;
  bool no_simulate = false;
};

std::vector<double> log_spaced(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i)
    v.push_back(n > 1 ? lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)) : lo);
  return v;
}

nlohmann::json sim_summary(const SimResult& r, double rate_hz) {
  return {{"rate_hz", rate_hz},
          {"class", to_string(r.stability.cls)},
          {"reason", r.stability.reason},
          {"max_position_m", r.metrics.max_position_m},
          {"max_rotation_deg", r.metrics.max_rotation_deg},
          {"min_tension_N", r.metrics.min_tension_N},
          {"plant_step_s", r.plant_step_s}};
}

// The bracket runs: the worst frozen pose held still, started 1e-5 m and 1e-5 rad off it (so
// every mode is excited, gently enough that no start-up command goes slack). This is the
// system the linearisation describes, so its class must flip between the two rates.
constexpr double kHoldRun_s = 0.5;
SimResult simulate_at(const Scenario& base, const Pose& pose, double rate_hz) {
  Scenario sc = base;
  sc.trajectory = make_hold(pose, 0.0);
  sc.sim.t_end_s = kHoldRun_s;
  sc.sim.offset_position_m = Vec3::Constant(1e-5 / std::sqrt(3.0));
  sc.sim.offset_rotation_rad = Vec3::Constant(1e-5 / std::sqrt(3.0));
  sc.sim.sampled = true;
  sc.sim.rate_hz = rate_hz;
  sc.sim.log_rate_hz = 0;
  sc.sim.progress = false;
  sc.sim.linear_analysis = false;
  return simulate(sc);
}

// The command that reproduces this output (for the report).
std::string command_of(const StabilityArgs& a) {
  std::string c = "build/studies/cdpr stability " + a.scenario;
  for (const std::string& n : a.controllers) c += " --controller " + n;
  if (!a.out.empty()) c += " --out " + a.out;
  if (a.poses != 9) c += " --poses " + std::to_string(a.poses);
  if (!a.map_scales.empty()) {
    c += " --map-scales";
    for (double s : a.map_scales) c += " " + format_shortest(s);
  }
  return c;
}

int run_stability(const StabilityArgs& a) {
  const Scenario loaded = load_scenario(a.scenario);
  std::vector<std::string> names = a.controllers;
  if (names.empty()) names = {"joint", "workspace", "idc", "integrated"};
  for (const std::string& n : names)
    if (!controller_registry().find(n))
      throw UsageError("--controller: expected one of " + controller_registry().choices() +
                       ", got \"" + n + "\"");
  StabilityOptions opt;
  opt.poses = a.poses;
  const std::vector<FrozenPose> poses = frozen_poses(loaded, opt.poses);

  nlohmann::json doc;
  doc["scenario"] = a.scenario;
  doc["h_max_s"] = loaded.sim.dt_s;
  doc["delay_samples"] = loaded.sim.delay_samples;
  doc["bracket"] = a.bracket;
  doc["frozen_poses_t_s"] = nlohmann::json::array();
  for (const FrozenPose& f : poses) doc["frozen_poses_t_s"].push_back(f.t_s);
  doc["controllers"] = nlohmann::json::array();

  std::printf("%s: %zu frozen poses at t = 0 .. %.3g s, h_max = %.3g s, delay %d samples\n",
              a.scenario.c_str(), poses.size(), poses.back().t_s, loaded.sim.dt_s,
              loaded.sim.delay_samples);
  std::string md =
      "| controller | gain scale | lowest stable rate (Hz) | rho there | simulated at 0.95x | "
      "simulated at 1.05x | unstable mode just below | RK4 largest stable step (s) |\n"
      "| --- | ---: | ---: | ---: | --- | --- | --- | ---: |\n";
  std::printf("%-12s %12s %8s %22s %22s %18s %12s %7s\n", "controller", "min rate Hz", "rho",
              "sim below", "sim above", "unstable mode", "RK4 h_max s", "wall s");
  for (const std::string& name : names) {
    const auto wall0 = std::chrono::steady_clock::now();
    Scenario sc = loaded;
    sc.controller.type = name;
    sc.controller.options = OptionValues{};
    if (sc.controller.gain_scale_auto) {
      sc.controller.gain_scale = auto_gain_scale(sc, sc.sim.rate_hz, sc.controller.gain_margin);
      sc.controller.gain_scale_auto = false;
    }
    const RateBoundary b = min_stable_rate(sc, opt);
    const ContinuousAnalysis c = analyse_continuous(sc, opt);
    nlohmann::json e;
    e["controller"] = name;
    e["gain_scale"] = sc.controller.gain_scale;
    e["found"] = b.found;
    e["stable_at_max_rate"] = b.stable_at_max;
    e["min_stable_rate_hz"] = b.found ? nlohmann::json(b.min_stable_rate_hz) : nlohmann::json();
    e["spectral_radius_above"] = b.above.spectral_radius;
    e["spectral_radius_below"] = b.below.spectral_radius;
    e["rate_below_hz"] = b.below.rate_hz;
    e["worst_pose_t_s"] = b.below.worst_t_s;
    e["unstable_mode"] = {{"frequency_hz", b.below.dominant.frequency_hz},
                          {"dof", dof_name(b.below.dominant.dof)},
                          {"modulus", std::abs(b.below.dominant.z)}};
    e["continuous"] = {{"max_real_part_per_s", c.max_real_part},
                       {"rk4_max_step_s", c.rk4_max_step_s},
                       {"worst_pose", c.worst_pose}};
    nlohmann::json eig = nlohmann::json::array();
    for (const auto& l : c.eigenvalues) eig.push_back({l.real(), l.imag()});
    e["continuous"]["eigenvalues_per_s"] = eig;
    std::string below = "-", above = "-";
    if (b.found && !a.no_simulate) {
      const double r_lo = b.min_stable_rate_hz * (1.0 - a.bracket);
      const double r_hi = b.min_stable_rate_hz * (1.0 + a.bracket);
      const Pose& worst = poses[static_cast<std::size_t>(b.below.worst_pose)].pose;
      const SimResult lo = simulate_at(sc, worst, r_lo), hi = simulate_at(sc, worst, r_hi);
      e["simulated_hold_s"] = kHoldRun_s;
      e["simulated_below"] = sim_summary(lo, r_lo);
      e["simulated_above"] = sim_summary(hi, r_hi);
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.4g Hz %s", r_lo, to_string(lo.stability.cls));
      below = buf;
      std::snprintf(buf, sizeof buf, "%.4g Hz %s", r_hi, to_string(hi.stability.cls));
      above = buf;
    }
    // Spectral radius against rate.
    nlohmann::json curve = nlohmann::json::array();
    for (double r : log_spaced(a.curve_lo, a.curve_hi, a.curve_n))
      curve.push_back(
          {{"rate_hz", r}, {"spectral_radius", analyse_sampled(sc, r, opt).spectral_radius}});
    e["curve"] = curve;
    // The map: gain scale x rate, and the boundary at each scale.
    if (!a.map_scales.empty()) {
      nlohmann::json map = nlohmann::json::array();
      for (double s : a.map_scales) {
        StabilityOptions os = opt;
        os.gain_scale = s;
        nlohmann::json row = {{"gain_scale", s}};
        nlohmann::json rho = nlohmann::json::array();
        for (double r : log_spaced(a.map_lo, a.map_hi, a.map_n))
          rho.push_back(analyse_sampled(sc, r, os).spectral_radius);
        row["spectral_radius"] = rho;
        const RateBoundary bs = min_stable_rate(sc, os);
        row["min_stable_rate_hz"] =
            bs.found ? nlohmann::json(bs.min_stable_rate_hz) : nlohmann::json();
        map.push_back(row);
      }
      e["map"] = {{"rates_hz", log_spaced(a.map_lo, a.map_hi, a.map_n)}, {"rows", map}};
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    e["wall_s"] = wall;
    doc["controllers"].push_back(e);
    char rate[32], mode[48];
    if (b.found)
      std::snprintf(rate, sizeof rate, "%.4g", b.min_stable_rate_hz);
    else
      std::snprintf(rate, sizeof rate, "%s", b.stable_at_max ? "< bracket" : "none");
    std::snprintf(mode, sizeof mode, "%.4g Hz %s", b.below.dominant.frequency_hz,
                  dof_name(b.below.dominant.dof));
    char line[512];
    std::snprintf(line, sizeof line, "| %s | %.4g | %s | %.4f | %s | %s | %s | %.3g |\n",
                  name.c_str(), sc.controller.gain_scale, rate, b.above.spectral_radius,
                  below.c_str(), above.c_str(), b.found ? mode : "-", c.rk4_max_step_s);
    md += line;
    std::printf("%-12s %12s %8.4f %22s %22s %18s %12.3g %7.2f\n", name.c_str(), rate,
                b.above.spectral_radius, below.c_str(), above.c_str(), b.found ? mode : "-",
                c.rk4_max_step_s, wall);
  }
  if (!a.out.empty()) {
    std::filesystem::create_directories(a.out);
    write_file_atomic(a.out + "/stability.json", doc.dump(2) + "\n");
    std::string head = "# Sampled-data stability of `" + a.scenario + "`\n\nMade by `" +
                       command_of(a) + "`. Method: docs/MODEL.md §Stability. " +
                       std::to_string(poses.size()) +
                       " frozen poses; the simulated checks run 0.5 s at the worst pose held "
                       "still. Data: `stability.json`.\n\n";
    write_file_atomic(a.out + "/stability.md", head + md);
    std::printf("wrote %s/stability.json and stability.md\n", a.out.c_str());
  }
  return 0;
}

Action configure(CLI::App& app) {
  auto a = std::make_shared<StabilityArgs>();
  app.add_option("SCENARIO.json", a->scenario, "scenario file")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--controller", a->controllers, "controller type (repeatable; default: the four)")
      ->type_name("NAME");
  app.add_option("--out", a->out, "write DIR/stability.json")->type_name("DIR");
  app.add_option("--poses", a->poses, "frozen poses along the path")
      ->check(integer(1, 10000))
      ->default_val(9);
  app.add_option("--bracket", a->bracket, "simulate at (1 -+ F) x the boundary rate")
      ->type_name("F")
      ->check(number(Bound::Positive))
      ->default_val(0.05);
  app.add_option("--curve-points", a->curve_n, "rates of the spectral-radius curve")
      ->check(integer(1, 10000))
      ->default_val(25);
  app.add_option("--curve-from", a->curve_lo, "lowest rate of the curve (Hz)")
      ->check(number(Bound::Positive))
      ->default_val(300);
  app.add_option("--curve-to", a->curve_hi, "highest rate of the curve (Hz)")
      ->check(number(Bound::Positive))
      ->default_val(1e5);
  app.add_option("--map-scales", a->map_scales, "gain scales of a gain x rate map")
      ->type_name("S")
      ->check(number(Bound::Positive));
  app.add_option("--map-rates", a->map_n, "rates of the map, log-spaced over --map-from..--map-to")
      ->check(integer(2, 10000))
      ->default_val(17);
  app.add_option("--map-from", a->map_lo, "lowest rate of the map (Hz)")
      ->check(number(Bound::Positive))
      ->default_val(500);
  app.add_option("--map-to", a->map_hi, "highest rate of the map (Hz)")
      ->check(number(Bound::Positive))
      ->default_val(1e5);
  app.add_flag("--no-simulate", a->no_simulate, "linear analysis only (no bracket runs)");
  return [a] {
    if (!(a->bracket < 1.0)) throw UsageError("--bracket: expected a fraction below 1");
    if (!(a->curve_lo < a->curve_hi)) throw UsageError("--curve-from: expected < --curve-to");
    if (!(a->map_lo < a->map_hi)) throw UsageError("--map-from: expected < --map-to");
    return run_stability(*a);
  };
}

const CommandRegistrar reg(
    {"stability", "linearised sampled-data stability per controller, checked by simulation",
     "cdpr stability SCENARIO.json [--controller NAME]... [--out DIR] [options]",
     "Per controller: the lowest stable zero-order-hold rate of the loop linearised about "
     "frozen poses of the path (bisection to 1 %), the classes of simulations at (1 -+ "
     "bracket) x that rate (0.5 s at the worst frozen pose, held still, from a 1e-5 offset), the "
     "dominant unstable mode just below it, and the largest stable "
     "RK4 step under continuous control. The plant step is h = T/ceil(T/dt_s), dt_s from the "
     "scenario. --map-scales S... adds a gain-scale x rate map of the spectral radius. "
     "Method: docs/MODEL.md §Stability.",
     configure});

}  // namespace
}  // namespace cdpr::cli
