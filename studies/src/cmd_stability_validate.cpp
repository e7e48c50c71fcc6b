// `cdpr stability-validate`: does the whole-loop linear verdict predict the simulation?
// (docs/MODEL.md §Whole-loop stability, issue of the validation: results/stability/whole_loop/.)
//
// For each controller x estimator (true pose, forward kinematics at each filter bandwidth) x
// drive (ideal, winch) x rate, with one sample of delay: the boundary gain scale s* of the
// linearised whole loop (boundary_gain_scale, every gain scaled together), then two simulations
// held still at the worst frozen pose from a 1e-6 offset, at 0.95 s* and 1.05 s*. The simulated
// verdict is the growth of the platform's speed between two windows of the run, [0.2 N, 0.4 N) and
// [0.8 N, N] periods: stable if the later window's largest speed is below the earlier one's and
// the run neither diverged nor went into a limit cycle, nor grew anywhere to 100 times its first
// error (an unstable mode that saturates into a bounded oscillation before the windows). N = 4 /
// |ln rho| of the linear verdict nearer 1 (the time for its mode to grow or decay by e^4), within
// [400, 20000] periods.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/json_view.hpp"
#include "cdpr/io/progress.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/simulator.hpp"
#include "cdpr/sim/stability.hpp"
#include "cli.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace cdpr::cli {
namespace {

struct ValidateArgs {
  std::string scenario;
  std::string out;
  std::vector<std::string> controllers;
  std::vector<double> rates{1000.0, 2000.0, 4000.0};
  std::vector<double> bandwidths{50.0, 100.0, 200.0};
  std::vector<std::string> drives{"ideal", "winch"};
  int poses = 3;
  int delay = 1;
  double s_max = 8.0;
  int threads = 0;
  bool quiet = false;
};

const std::vector<std::string> kControllers = {"joint",   "workspace",    "idc",     "integrated",
                                               "idc_eso", "idc_integral", "adaptive"};

// WireX's IPAnema winch and a 2 mm steel rope, as in studies/sensitivity_winch_inertia.json: the
// drum's inertia fed forward, the stretch compensated with the true EA.
constexpr double kWinchEA_N = 2e5;
nlohmann::json winch_plant() {
  return {{"cable_model", "elastic"},
          {"drive", "winch"},
          {"cable_EA_N", kWinchEA_N},
          {"cable_damping_N_s", 100.0},
          {"inertia_feedforward", true},
          {"winch", {{"inertia_kg_m2", 0.001527}, {"gear_ratio", 3.0}, {"drum_radius_m", 0.1}}}};
}

struct Combo {
  std::string controller, estimator, drive;
  double bandwidth_hz = 0.0;  ///< 0: the true pose
  double rate_hz = 0.0;
};

struct SimVerdict {
  bool stable = false;
  double early = 0.0, late = 0.0;  ///< the windows' largest speed (m/s, a rotation at the radius)
  double start = 0.0, peak = 0.0;  ///< the error at the first period and the run's largest
  std::string cls;                 ///< the run's stability class
  long periods = 0;
  int direction = 0;  ///< the offset's direction (kOffsetSigns) of the run reported
};

struct LoopVerdict {
  bool stable = false;
  double early = 0.0, late = 0.0;
};

struct Row {
  Combo c;
  std::string outcome;  ///< "boundary", "stable at every scale", "unstable at every scale", error
  double s_star = 0.0, rho_below = 0.0, rho_above = 0.0, worst_t_s = 0.0;
  int states = 0;
  SimVerdict below, above;
  LoopVerdict loop_below, loop_above;
  bool agrees = false;
  bool marginal = false;  ///< disagrees only on sides where |ln rho| < 2e-4: too slow to tell
  std::string notes;
  double wall_s = 0.0;
};

Scenario variant(const nlohmann::json& base, const std::string& source, const std::string& dir,
                 const Combo& c, int delay) {
  nlohmann::json j = base;
  j["controller"]["type"] = c.controller;
  j["controller"].erase("options");
  // The analysis freezes the adaptive law's parameters (its stated assumption); the simulations
  // check that model, so they freeze them too (gains 0).
  if (c.controller == "adaptive") {
    j["controller"]["adaptation_gain_mass"] = 0.0;
    j["controller"]["adaptation_gain_inertia"] = 0.0;
  }
  j["controller"]["gain_scale"] = 1.0;
  j["controller"].erase("gain_margin");
  nlohmann::json& ctl = j["simulator"]["control"];
  ctl = {{"mode", "sampled"}, {"rate_hz", c.rate_hz}, {"delay_samples", delay}};
  if (c.bandwidth_hz > 0.0) {
    ctl["estimator"] = "forward_kinematics";
    ctl["velocity_bandwidth_hz"] = c.bandwidth_hz;
  }
  if (c.drive == "winch") {
    j["plant"] = winch_plant();
    j["controller"]["stretch_compensation_EA_N"] = kWinchEA_N;
  }
  j["simulator"]["log_rate_hz"] = 0;
  j["simulator"].erase("linear_analysis");
  return scenario_from_json(j, source, dir);
}

double radius_of(const RobotModel& r) {
  const Mat3M& b = r.platform_anchors();
  double s = 0.0;
  for (int i = 0; i < b.cols(); ++i) s += b.col(i).norm();
  return b.cols() > 0 && s > 0 ? s / static_cast<double>(b.cols()) : 1.0;
}

// The largest of x over the fraction [from, to) of its length: the windows both tests compare.
double window_max(const std::vector<double>& x, double from, double to) {
  const auto n = static_cast<double>(x.size());
  double m = 0.0;
  for (auto k = static_cast<std::size_t>(from * n); k < static_cast<std::size_t>(to * n); ++k)
    m = std::max(m, x[k]);
  return m;
}

// The directions of the 1e-6 offset, position then rotation signs: the first is the default;
// the others are tried above the boundary where the distribution's active set switches at the
// pose (a piecewise map: the worst piece is met only by some perturbations).
const double kOffsetSigns[4][6] = {
    {1, 1, 1, 1, 1, 1}, {-1, -1, -1, -1, -1, -1}, {1, -1, 1, -1, 1, -1}, {-1, 1, -1, 1, -1, 1}};

SimVerdict simulate_held(Scenario sc, const Pose& pose, double scale, long periods,
                         int direction = 0) {
  sc.controller.gain_scale *= scale;
  sc.trajectory = make_hold(pose, 0.0);
  sc.sim.t_end_s = static_cast<double>(periods) / sc.sim.rate_hz;
  const double* sg = kOffsetSigns[direction];
  sc.sim.offset_position_m = Vec3(sg[0], sg[1], sg[2]) * (1e-6 / std::sqrt(3.0));
  sc.sim.offset_rotation_rad = Vec3(sg[3], sg[4], sg[5]) * (1e-6 / std::sqrt(3.0));
  sc.sim.log_rate_hz = 0;
  sc.sim.progress = false;
  sc.sim.linear_analysis = false;
  Simulator sim(sc);
  const double radius = radius_of(*sc.plant_robot);
  // e: the pose error; u: the platform's speed. The speed is what the windows compare: it
  // vanishes at the loop's equilibrium wherever that settles, whereas the error tends to the
  // equilibrium's offset from the pose (a few 1e-7 m at gain scales of 1e-3, where a slight
  // model mismatch is hardly corrected), which would hide a slowly decaying mode.
  std::vector<double> e, u;
  e.reserve(static_cast<std::size_t>(periods) + 1);
  u.reserve(static_cast<std::size_t>(periods) + 1);
  while (sim.step() == StepStatus::Running) {
    const PlantState s = sim.state();
    const Vec6 err = pose_error(pose, s.pose());
    e.push_back(err.head<3>().norm() + radius * err.tail<3>().norm());
    u.push_back(s.v_world.norm() + radius * s.w_world.norm());
  }
  SimVerdict v;
  v.periods = static_cast<long>(e.size());
  const SimResult& r = sim.result();
  v.cls = to_string(r.stability.cls);
  v.early = window_max(u, 0.2, 0.4);
  v.late = window_max(u, 0.8, 1.0);
  const bool diverged = r.status == RunStatus::Diverged;
  // An unstable mode may grow into a bounded nonlinear oscillation (millimetres, tensions on
  // their bounds) before the windows: growth by 100 times the start's error counts as unstable.
  v.start = e.empty() ? 0.0 : e.front();
  v.peak = e.empty() ? 0.0 : *std::max_element(e.begin(), e.end());
  v.stable = !diverged && r.stability.cls == StabilityClass::Stable && v.late < v.early &&
             !(v.peak > 100.0 * v.start);
  if (diverged) v.late = std::numeric_limits<double>::infinity();
  return v;
}

// The second test: the loop's own state. The simulator's periods (loop_periods) from the
// operating point perturbed in every loop state at once (seeded, 1e-7 of each coordinate's size),
// so that a mode living mostly in the observer, the filter or the drums, hardly visible in the
// platform's motion, is excited and seen. Its verdict compares the largest state increment per
// period between the same two windows.
LoopVerdict loop_verdict(const Scenario& sc, double rate_hz, const FrozenPose& fp, double scale,
                         long periods, int poses) {
  StabilityOptions o;
  o.poses = poses;
  o.gain_scale = scale;
  const LoopLinearisation lin = linearise_loop(sc, rate_hz, fp, o);
  const Eigen::Index n = lin.z0.size();
  Eigen::VectorXd w(n), z = lin.z0;
  std::mt19937_64 rng(0x7a11 + static_cast<std::uint64_t>(rate_hz));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Eigen::Index j = 0; j < n; ++j) {
    w[j] = 1.0 / std::max(1.0, std::abs(lin.z0[j]));
    z[j] += 1e-7 * u(rng) / w[j];
  }
  const std::vector<Eigen::VectorXd> zs =
      loop_periods(sc, rate_hz, fp, z, static_cast<int>(periods), o);
  LoopVerdict v;
  if (static_cast<long>(zs.size()) < periods) {
    v.late = std::numeric_limits<double>::infinity();
    return v;  // diverged
  }
  std::vector<double> d(zs.size(), 0.0);
  for (std::size_t k = 1; k < zs.size(); ++k) d[k] = (zs[k] - zs[k - 1]).cwiseProduct(w).norm();
  v.early = window_max(d, 0.2, 0.4);
  v.late = window_max(d, 0.8, 1.0);
  v.stable = std::isfinite(v.late) && v.late < v.early;
  return v;
}

long periods_for(double rho_a, double rho_b) {
  const double l = std::min(std::abs(std::log(rho_a)), std::abs(std::log(rho_b)));
  const double n = l > 0.0 ? 4.0 / l : 20000.0;
  return static_cast<long>(std::clamp(n, 400.0, 20000.0));
}

Row run_combo(const nlohmann::json& base, const std::string& source, const std::string& dir,
              const Combo& c, const ValidateArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  Row row;
  row.c = c;
  try {
    const Scenario sc = variant(base, source, dir, c, a.delay);
    StabilityOptions opt;
    opt.poses = a.poses;
    const GainBoundary g = boundary_gain_scale(sc, c.rate_hz, a.s_max, opt);
    if (g.stable_at_max) {
      row.outcome = "stable at every scale";
    } else if (!g.found) {
      row.outcome = "unstable at every scale";
    } else {
      row.outcome = "boundary";
      row.s_star = std::sqrt(g.stable_scale * g.unstable_scale);
      StabilityOptions lo = opt, hi = opt;
      lo.gain_scale = 0.95 * row.s_star;
      hi.gain_scale = 1.05 * row.s_star;
      const SampledAnalysis al = analyse_sampled(sc, c.rate_hz, lo);
      const SampledAnalysis ah = analyse_sampled(sc, c.rate_hz, hi);
      row.rho_below = al.spectral_radius;
      row.rho_above = ah.spectral_radius;
      row.states = ah.states;
      row.worst_t_s = ah.worst_t_s;
      for (const std::string& n : ah.notes) row.notes += (row.notes.empty() ? "" : "; ") + n;
      const Pose worst = frozen_poses(sc, a.poses)[static_cast<std::size_t>(ah.worst_pose)].pose;
      const long n = periods_for(row.rho_below, row.rho_above);
      row.below = simulate_held(sc, worst, 0.95 * row.s_star, n);
      row.above = simulate_held(sc, worst, 1.05 * row.s_star, n);
      const bool switching = std::any_of(
          ah.notes.begin(), ah.notes.end(),
          [](const std::string& t) { return t.find("active set switches") != std::string::npos; });
      if (row.above.stable && switching)
        for (int d = 1; d < 4 && row.above.stable; ++d) {
          row.above = simulate_held(sc, worst, 1.05 * row.s_star, n, d);
          row.above.direction = d;
        }
      const FrozenPose wp = frozen_poses(sc, a.poses)[static_cast<std::size_t>(ah.worst_pose)];
      row.loop_below = loop_verdict(sc, c.rate_hz, wp, 0.95 * row.s_star, n, a.poses);
      row.loop_above = loop_verdict(sc, c.rate_hz, wp, 1.05 * row.s_star, n, a.poses);
      row.agrees =
          row.below.stable && row.loop_below.stable && !(row.above.stable && row.loop_above.stable);
      // A mode whose |rho - 1| is below 2e-4 grows or decays by less than e^4 in the longest
      // run: where every side the simulation disagrees on is such a side, it cannot decide,
      // and the row says so.
      const auto slow = [](double rho) { return std::abs(std::log(rho)) < 4.0 / 20000.0; };
      row.marginal = !row.agrees && (row.below.stable || slow(row.rho_below)) &&
                     (!row.above.stable || slow(row.rho_above));
    }
  } catch (const std::exception& e) {
    row.outcome = std::string("refused: ") + e.what();
  }
  row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return row;
}

std::string estimator_name(const Combo& c) {
  if (c.bandwidth_hz <= 0.0) return "true_pose";
  char b[48];
  std::snprintf(b, sizeof b, "fk_%gHz", c.bandwidth_hz);
  return b;
}

std::string g4(double x) {
  if (!std::isfinite(x)) return std::isnan(x) ? "" : "inf";
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}

std::string csv_quote(const std::string& s) {
  std::string o = "\"";
  for (char ch : s) o += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return o + "\"";
}

int run_validate(const ValidateArgs& a) {
  const nlohmann::json base = read_json_file(a.scenario);
  const std::string dir = std::filesystem::path(a.scenario).parent_path().string();
  std::vector<Combo> combos;
  const std::vector<std::string>& ctrls = a.controllers.empty() ? kControllers : a.controllers;
  std::vector<double> bws{0.0};
  bws.insert(bws.end(), a.bandwidths.begin(), a.bandwidths.end());
  for (const std::string& ctl : ctrls)
    for (double bw : bws)
      for (const std::string& d : a.drives)
        for (double r : a.rates) combos.push_back({ctl, "", d, bw, r});
  for (Combo& c : combos) c.estimator = estimator_name(c);
  // Every variant is read once before any work, so that a bad input is refused at once.
  for (const Combo& c : combos)
    (void)variant(base, a.scenario, dir.empty() ? "." : dir, c, a.delay);

  std::vector<Row> rows(combos.size());
  Progress bar("stability-validate");
  long done = 0;
  const int threads = a.threads > 0 ? a.threads : 0;
#ifdef _OPENMP
  if (threads > 0) omp_set_num_threads(threads);
#endif
  // Winch runs cost most: the longest first (a dynamic schedule over the combos in that order).
  std::vector<std::size_t> order(combos.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return (combos[x].drive == "winch") > (combos[y].drive == "winch");
  });
#pragma omp parallel for schedule(dynamic, 1)
  for (long k = 0; k < static_cast<long>(order.size()); ++k) {
    const std::size_t i = order[static_cast<std::size_t>(k)];
    rows[i] = run_combo(base, a.scenario, dir.empty() ? "." : dir, combos[i], a);
#pragma omp critical
    {
      ++done;
      if (!a.quiet)
        bar.update(
            static_cast<double>(done) / static_cast<double>(combos.size()),
            "(" + std::to_string(done) + " of " + std::to_string(combos.size()) + " combinations)");
    }
  }
  if (!a.quiet) bar.finish();

  // Tables.
  std::ostringstream csv;
  csv << "controller,estimator,drive,rate_hz,outcome,boundary_gain_scale,rho_at_0.95,"
         "rho_at_1.05,loop_states,worst_t_s,sim_below_stable,sim_below_class,sim_below_early,"
         "sim_below_late,sim_above_stable,sim_above_class,sim_above_early,sim_above_late,"
         "loop_below_stable,loop_above_stable,periods,agrees,marginal,notes,wall_s\n";
  nlohmann::json doc;
  doc["scenario"] = a.scenario;
  doc["delay_samples"] = a.delay;
  doc["poses"] = a.poses;
  doc["rows"] = nlohmann::json::array();
  int boundaries = 0, agree = 0, none_stable = 0, none_unstable = 0, refused = 0, marginal = 0;
  for (const Row& r : rows) {
    const bool b = r.outcome == "boundary";
    boundaries += b;
    agree += b && r.agrees;
    marginal += b && r.marginal && !r.agrees;
    none_stable += r.outcome == "stable at every scale";
    none_unstable += r.outcome == "unstable at every scale";
    refused += r.outcome.rfind("refused", 0) == 0;
    csv << r.c.controller << "," << r.c.estimator << "," << r.c.drive << "," << g4(r.c.rate_hz)
        << "," << csv_quote(r.outcome) << "," << (b ? g4(r.s_star) : "") << ","
        << (b ? g4(r.rho_below) : "") << "," << (b ? g4(r.rho_above) : "") << ","
        << (b ? std::to_string(r.states) : "") << "," << (b ? g4(r.worst_t_s) : "") << ","
        << (b ? (r.below.stable ? "true" : "false") : "") << "," << (b ? r.below.cls : "") << ","
        << (b ? g4(r.below.early) : "") << "," << (b ? g4(r.below.late) : "") << ","
        << (b ? (r.above.stable ? "true" : "false") : "") << "," << (b ? r.above.cls : "") << ","
        << (b ? g4(r.above.early) : "") << "," << (b ? g4(r.above.late) : "") << ","
        << (b ? (r.loop_below.stable ? "true" : "false") : "") << ","
        << (b ? (r.loop_above.stable ? "true" : "false") : "") << ","
        << (b ? std::to_string(r.below.periods) : "") << ","
        << (b ? (r.agrees ? "true" : "false") : "") << ","
        << (b ? (r.marginal ? "true" : "false") : "") << "," << csv_quote(r.notes) << ","
        << g4(r.wall_s) << "\n";
    nlohmann::json e = {
        {"controller", r.c.controller},
        {"estimator", r.c.estimator},
        {"velocity_bandwidth_hz",
         r.c.bandwidth_hz > 0 ? nlohmann::json(r.c.bandwidth_hz) : nlohmann::json()},
        {"drive", r.c.drive},
        {"rate_hz", r.c.rate_hz},
        {"outcome", r.outcome},
        {"wall_s", r.wall_s}};
    if (b) {
      e["boundary_gain_scale"] = r.s_star;
      e["rho_at_0.95"] = r.rho_below;
      e["rho_at_1.05"] = r.rho_above;
      e["loop_states"] = r.states;
      e["agrees"] = r.agrees;
      e["marginal"] = r.marginal;
      e["sim_below"] = {{"stable", r.below.stable},  {"class", r.below.cls},
                        {"early", r.below.early},    {"late", r.below.late},
                        {"start", r.below.start},    {"peak", r.below.peak},
                        {"periods", r.below.periods}};
      e["sim_above"] = {{"stable", r.above.stable},
                        {"class", r.above.cls},
                        {"early", r.above.early},
                        {"late", std::isfinite(r.above.late) ? nlohmann::json(r.above.late)
                                                             : nlohmann::json("inf")},
                        {"start", r.above.start},
                        {"peak", std::isfinite(r.above.peak) ? nlohmann::json(r.above.peak)
                                                             : nlohmann::json("inf")},
                        {"periods", r.above.periods}};
      e["sim_above"]["direction"] = r.above.direction;
      const auto loop_json = [](const LoopVerdict& l) {
        return nlohmann::json{
            {"stable", l.stable},
            {"early", l.early},
            {"late", std::isfinite(l.late) ? nlohmann::json(l.late) : nlohmann::json("inf")}};
      };
      e["loop_below"] = loop_json(r.loop_below);
      e["loop_above"] = loop_json(r.loop_above);
      e["notes"] = r.notes;
    }
    doc["rows"].push_back(e);
  }
  doc["summary"] = {{"combinations", rows.size()},
                    {"boundaries", boundaries},
                    {"agree", agree},
                    {"stable_at_every_scale", none_stable},
                    {"unstable_at_every_scale", none_unstable},
                    {"refused", refused},
                    {"marginal_disagreements", marginal}};
  std::filesystem::create_directories(a.out);
  write_file_atomic(a.out + "/validation.csv", csv.str());
  write_file_atomic(a.out + "/validation.json", doc.dump(2) + "\n");
  std::printf(
      "stability-validate: %zu combinations: %d with a boundary, %d of them bracketed by "
      "the simulations (stable at 0.95 s*, not at 1.05 s*); %d stable at every scale up "
      "to %g, %d unstable at every scale, %d refused\n",
      rows.size(), boundaries, agree, none_stable, a.s_max, none_unstable, refused);
  for (const Row& r : rows)
    if (r.outcome == "boundary" && !r.agrees)
      std::printf(
          "  disagrees%s: %s, %s, %s, %g Hz: s* = %.4g, simulated %s at 0.95 s*, %s at 1.05 "
          "s*\n",
          r.marginal ? " (marginal: |rho - 1| < 2e-4)" : "", r.c.controller.c_str(),
          r.c.estimator.c_str(), r.c.drive.c_str(), r.c.rate_hz, r.s_star,
          r.below.stable ? "stable" : "not stable", r.above.stable ? "stable" : "not stable");
  std::printf("wrote %s/validation.csv and validation.json\n", a.out.c_str());
  return 0;
}

Action configure(CLI::App& app) {
  auto a = std::make_shared<ValidateArgs>();
  app.add_option("SCENARIO.json", a->scenario, "scenario file (robot, gains, path, dt_s)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", a->out, "write DIR/validation.csv and validation.json")
      ->required()
      ->type_name("DIR");
  app.add_option("--controller", a->controllers, "controller type (repeatable; default: all seven)")
      ->type_name("NAME");
  app.add_option("--rates", a->rates, "control rates (Hz, 10 .. 1e5)")
      ->check(number_in(10.0, 1e5))
      ->default_str("1000 2000 4000");
  app.add_option("--bandwidths", a->bandwidths,
                 "velocity filter bandwidths of the forward-kinematics estimator (Hz, 1 .. 1e4)")
      ->check(number_in(1.0, 1e4))
      ->default_str("50 100 200");
  app.add_option("--drives", a->drives, "drives: ideal, winch")
      ->check(CLI::IsMember({"ideal", "winch"}))
      ->default_str("ideal winch");
  app.add_option("--poses", a->poses, "frozen poses along the path")
      ->check(integer(1, 100))
      ->default_val(3);
  app.add_option("--delay", a->delay, "samples of measurement delay")
      ->check(integer(0, 10))
      ->default_val(1);
  app.add_option("--max-scale", a->s_max, "largest gain scale searched (1e-3 .. 1e3)")
      ->check(number_in(1e-3, 1e3))
      ->default_val(8.0);
  app.add_option("--threads", a->threads, "OpenMP threads (0: all cores)")
      ->check(integer(0, 1024))
      ->default_val(0);
  app.add_flag("--quiet", a->quiet, "no progress on stderr");
  return [a] {
    prepare_output("--out", a->out, OutputKind::Folder);
    return run_validate(*a);
  };
}

const CommandRegistrar reg(
    {"stability-validate", "does the whole-loop linear stability verdict predict the simulation?",
     "cdpr stability-validate SCENARIO.json --out DIR [--controller NAME]... [options]",
     "For each controller x estimator (true pose, forward kinematics at each --bandwidths) x "
     "drive (--drives) x rate (--rates), with --delay samples of delay: the boundary gain scale "
     "s* of the linearised whole loop, then simulations held still at the worst frozen pose "
     "from a 1e-6 offset at 0.95 s* and 1.05 s*; the verdict agrees when the first is stable "
     "and the second is not. Method: docs/MODEL.md §Whole-loop stability.",
     configure});

}  // namespace
}  // namespace cdpr::cli
