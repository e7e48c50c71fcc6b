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
#include "cdpr/io/progress.hpp"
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
  bool no_simulate = false, force = false, quiet = false;
};

// The documented ranges (docs/INPUT_LIMITS.md), checked before any work. Rates: what the
// library's boundary search brackets (StabilityOptions: 1 Hz .. 1 MHz); a period of 1 s is
// 2e4 plant steps of the paper's 5e-5 s, and 1 MHz is 10 periods above the library's 1e-7 s
// floor. Scales: 1e-6 .. 1e3 of the scenario's gains, where the spectral radius stays finite
// at both ends of the rates (a loop at 1e3 is unstable at every rate already).
constexpr double kMinRate_Hz = 1.0, kMaxRate_Hz = 1e6;
constexpr double kMinScale = 1e-6, kMaxScale = 1e3;
constexpr std::size_t kMaxScales = 1000;
// Linearisations (one frozen pose at one rate) of the curve and the map together.
constexpr double kMaxLinearisations = 1e6;
// Estimated RK4 plant steps per controller: ~15 s at ~1.5 us a step; --force up to 1e10.
constexpr double kMaxPlantSteps = 1e7, kMaxPlantStepsForced = 1e10;
constexpr double kSecondsPerStep = 1.5e-6;  // measured: a linearisation's RK4 step

// Plant steps of one linearisation at `rate_hz` over `poses` frozen poses: `states`
// coordinates (loop_state_size_bound), two period maps each (central differences), ceil(T/dt)
// RK4 steps each.
double linearisation_steps(double rate_hz, double dt_s, int poses, double states) {
  const double k = std::max(1.0, std::ceil(1.0 / (rate_hz * dt_s) - 1e-9));
  return static_cast<double>(poses) * 2.0 * states * k;
}

struct WorkEstimate {
  double curve = 0, map = 0, boundary = 0, bracket = 0;
  double total() const { return curve + map + boundary + bracket; }
};

std::vector<double> log_spaced(double lo, double hi, int n);

// "1.34e+08": three digits are enough for an estimate.
std::string approx(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

// The work of one controller. The boundary search is counted as its scan from 1 MHz down to
// 1 kHz and 7 bisection steps there (a loop stable below 1 kHz costs more).
WorkEstimate estimate_work(const StabilityArgs& a, double dt_s, double states) {
  auto lin = [&](double r) { return linearisation_steps(r, dt_s, a.poses, states); };
  double boundary = 7.0 * lin(1e3);
  for (double r = kMaxRate_Hz; r >= 1e3 * (1 - 1e-12); r /= std::pow(10.0, 1.0 / 8.0))
    boundary += lin(r);
  WorkEstimate w;
  for (double r : log_spaced(a.curve_lo, a.curve_hi, a.curve_n)) w.curve += lin(r);
  for (std::size_t s = 0; s < a.map_scales.size(); ++s) {
    for (double r : log_spaced(a.map_lo, a.map_hi, a.map_n)) w.map += lin(r);
    w.map += boundary;
  }
  w.boundary = boundary;
  if (!a.no_simulate) w.bracket = 2.0 * std::ceil(0.5 / dt_s);  // the two 0.5 s hold runs
  return w;
}

// The command-line ranges that need no scenario.
void check_ranges(const StabilityArgs& a) {
  if (!(a.bracket < 1.0))
    throw UsageError("--bracket: expected a number in (0, 1), got " + format_shortest(a.bracket));
  if (!(a.curve_lo < a.curve_hi))
    throw UsageError("--curve-from, --curve-to: expected --curve-from < --curve-to, got " +
                     format_shortest(a.curve_lo) + " and " + format_shortest(a.curve_hi) + " Hz");
  if (!(a.map_lo < a.map_hi))
    throw UsageError("--map-from, --map-to: expected --map-from < --map-to, got " +
                     format_shortest(a.map_lo) + " and " + format_shortest(a.map_hi) + " Hz");
  if (a.map_scales.size() > kMaxScales)
    throw UsageError("--map-scales: expected at most 1000 scales, got " +
                     std::to_string(a.map_scales.size()));
  const double lins =
      static_cast<double>(a.poses) *
      (a.curve_n + static_cast<double>(a.map_scales.size()) * (a.map_scales.empty() ? 0 : a.map_n));
  if (lins > kMaxLinearisations)
    throw UsageError(
        "--poses " + std::to_string(a.poses) + " x (--curve-points " + std::to_string(a.curve_n) +
        " + --map-scales " + std::to_string(a.map_scales.size()) + " x --map-rates " +
        std::to_string(a.map_n) + "): expected at most 1e6 linearisations, got " + approx(lins) +
        " (each at least 24 plant steps: >= " + approx(24.0 * lins) + " steps a controller)");
}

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
  // The work, before any: a step far below the paper's makes every linearisation long.
  const double states = loop_state_size_bound(loaded, loaded.sim.delay_samples);
  const WorkEstimate w = estimate_work(a, loaded.sim.dt_s, states);
  const double limit = a.force ? kMaxPlantStepsForced : kMaxPlantSteps;
  if (!(w.total() <= limit))
    throw ConfigError(a.scenario + ": simulator.dt_s: " + format_shortest(loaded.sim.dt_s) +
                      " s with --poses " + std::to_string(a.poses) + ": the analysis is about " +
                      approx(w.total()) + " plant steps per controller (curve " + approx(w.curve) +
                      ", map " + approx(w.map) + ", boundary search " + approx(w.boundary) +
                      ", bracket runs " + approx(w.bracket) + "; about " +
                      approx(w.total() * kSecondsPerStep) + " s), expected at most " +
                      approx(limit) + (a.force ? "" : " (--force allows up to 1e10)"));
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
  // Progress in estimated plant steps (the work estimate's terms), controller by controller.
  Progress bar("stability");
  const double total = w.total() * static_cast<double>(names.size());
  double done = 0.0;
  std::string what;
  const auto advance = [&](double steps) {
    done += steps;
    if (!a.quiet) bar.update(total > 0.0 ? done / total : 1.0, what);
  };
  const auto lin = [&](double r) {
    return linearisation_steps(r, loaded.sim.dt_s, a.poses, states);
  };
  for (const std::string& name : names) {
    what = "(" + name + ", controller " +
           std::to_string(static_cast<std::size_t>(&name - names.data()) + 1) + " of " +
           std::to_string(names.size()) + ")";
    advance(0.0);
    const auto wall0 = std::chrono::steady_clock::now();
    Scenario sc = loaded;
    sc.controller.type = name;
    sc.controller.options = OptionValues{};
    if (sc.controller.gain_scale_auto) {
      sc.controller.gain_scale = auto_gain_scale(sc, sc.sim.rate_hz, sc.controller.gain_margin);
      sc.controller.gain_scale_auto = false;
    }
    const RateBoundary b = min_stable_rate(sc, opt);
    advance(w.boundary);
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
    // What the verdict covers (docs/MODEL.md §Whole-loop stability): the state's size, its
    // assumptions, and where the linearisation cannot be trusted, the reason instead of a number.
    const SampledAnalysis probe = analyse_sampled(sc, sc.sim.rate_hz, opt);
    e["loop_states"] = probe.states;
    e["whole_loop"] = opt.whole_loop;
    e["notes"] = probe.notes;
    const std::string& untrusted = !b.untrusted.empty() ? b.untrusted : probe.untrusted;
    e["untrusted"] = untrusted.empty() ? nlohmann::json() : nlohmann::json(untrusted);
    if (!untrusted.empty()) {
      e["spectral_radius_above"] = nullptr;
      e["spectral_radius_below"] = nullptr;
    }
    for (const std::string& n : probe.notes)
      std::fprintf(stderr, "stability: %s: note: %s\n", name.c_str(), n.c_str());
    if (!untrusted.empty())
      std::fprintf(stderr,
                   "stability: %s: no spectral radius: the linearisation cannot be trusted, %s\n",
                   name.c_str(), untrusted.c_str());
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
    advance(w.bracket);
    // Spectral radius against rate.
    nlohmann::json curve = nlohmann::json::array();
    for (double r : log_spaced(a.curve_lo, a.curve_hi, a.curve_n)) {
      curve.push_back(
          {{"rate_hz", r}, {"spectral_radius", analyse_sampled(sc, r, opt).spectral_radius}});
      advance(lin(r));
    }
    e["curve"] = curve;
    // The map: gain scale x rate, and the boundary at each scale.
    if (!a.map_scales.empty()) {
      nlohmann::json map = nlohmann::json::array();
      for (double s : a.map_scales) {
        StabilityOptions os = opt;
        os.gain_scale = s;
        nlohmann::json row = {{"gain_scale", s}};
        nlohmann::json rho = nlohmann::json::array();
        for (double r : log_spaced(a.map_lo, a.map_hi, a.map_n)) {
          rho.push_back(analyse_sampled(sc, r, os).spectral_radius);
          advance(lin(r));
        }
        row["spectral_radius"] = rho;
        const RateBoundary bs = min_stable_rate(sc, os);
        advance(w.boundary);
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
    if (!untrusted.empty())
      std::snprintf(rate, sizeof rate, "%s", "untrusted");
    else if (b.found)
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
    bar.clear();
    std::printf("%-12s %12s %8.4f %22s %22s %18s %12.3g %7.2f\n", name.c_str(), rate,
                b.above.spectral_radius, below.c_str(), above.c_str(), b.found ? mode : "-",
                c.rk4_max_step_s, wall);
    std::fflush(stdout);
  }
  if (!a.quiet) bar.finish();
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
  app.add_option("--bracket", a->bracket, "simulate at (1 -+ F) x the boundary rate, F in (0, 1)")
      ->type_name("F")
      ->check(number(Bound::Positive))
      ->default_val(0.05);
  app.add_option("--curve-points", a->curve_n, "rates of the spectral-radius curve")
      ->check(integer(1, 10000))
      ->default_val(25);
  app.add_option("--curve-from", a->curve_lo, "lowest rate of the curve (Hz, 1 .. 1e6)")
      ->check(number_in(kMinRate_Hz, kMaxRate_Hz))
      ->default_val(300);
  app.add_option("--curve-to", a->curve_hi, "highest rate of the curve (Hz, 1 .. 1e6)")
      ->check(number_in(kMinRate_Hz, kMaxRate_Hz))
      ->default_val(1e5);
  app.add_option("--map-scales", a->map_scales,
                 "gain scales of a gain x rate map (1e-6 .. 1e3, at most 1000)")
      ->type_name("S")
      ->check(number_in(kMinScale, kMaxScale));
  app.add_option("--map-rates", a->map_n, "rates of the map, log-spaced over --map-from..--map-to")
      ->check(integer(2, 10000))
      ->default_val(17);
  app.add_option("--map-from", a->map_lo, "lowest rate of the map (Hz, 1 .. 1e6)")
      ->check(number_in(kMinRate_Hz, kMaxRate_Hz))
      ->default_val(500);
  app.add_option("--map-to", a->map_hi, "highest rate of the map (Hz, 1 .. 1e6)")
      ->check(number_in(kMinRate_Hz, kMaxRate_Hz))
      ->default_val(1e5);
  app.add_flag("--no-simulate", a->no_simulate, "linear analysis only (no bracket runs)");
  app.add_flag("--quiet", a->quiet, "no progress on stderr");
  app.add_flag("--force", a->force,
               "allow more than 1e7 estimated plant steps per controller (up to 1e10)");
  return [a] {
    check_ranges(*a);
    // Before the scenario is read and analysed: an unwritable --out costs milliseconds.
    if (!a->out.empty()) prepare_output("--out", a->out, OutputKind::Folder);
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
