#include "sim_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "cdpr/dynamics/plant.hpp"
#include "cdpr/io/json_view.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/sim/stability.hpp"

namespace cdpr::detail {

namespace {

// Three significant digits: a derived rate or step in a message, not a value to copy back.
std::string format_g3(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

constexpr double kInternalForceRate_Hz = 2000.0;  // docs/MODEL.md §Metrics

void check_scenario(const Scenario& sc) {
  std::string why;
  if (!sc.sim.validate(&why)) throw ConfigError("simulator: " + why);
  if (!sc.controller.validate(&why)) throw ConfigError("controller: " + why);
  if (!sc.plant_robot || !sc.controller_robot || !sc.trajectory)
    throw ConfigError("scenario: robot, controller model and trajectory are required");
  if (sc.plant_robot->num_cables() != sc.controller_robot->num_cables())
    throw ConfigError("scenario: the controller's model and the plant have different cable counts");
}

// A winch adds the drum states, whose fastest mode can need a shorter RK4 step than dt_s
// (docs/MODEL.md §Elastic cables and winches): the step is then chosen from it.
double drive_limited_step(const Scenario& sc, const DriveModel& drive, const CableDrives& drives) {
  const RobotModel& truth = *sc.plant_robot;
  const int m = truth.num_cables();
  double dt = sc.sim.dt_s;
  if (drives.state_size() == 0) return dt;
  Reference r0;
  sc.trajectory->evaluate(0.0, r0);
  DynamicsData d0(truth);
  compute_dynamics(truth, sc.plant.cables, r0.pose, r0.twist, d0);
  const Eigen::LDLT<Mat6> ldlt(d0.M);
  VecM inv_mass(m);
  for (int i = 0; i < m; ++i) {
    const Vec6 Ji = d0.kin.J.row(i).transpose();
    inv_mass[i] = Ji.dot(ldlt.solve(Ji));
  }
  const double gs = sc.controller.gain_scale_auto ? 1.0 : sc.controller.gain_scale;
  const double Kpj = gs * sc.controller.Kpj, Kvj = gs * sc.controller.Kvj;
  const double rate = drives.fastest_rate(d0.kin.L, inv_mass, Kpj, Kvj);
  // A step below the floor would be silently too long for the drive's fastest mode: refused,
  // naming the term of CableDrives::fastest_rate that dominates it.
  if (!(rate < 1.0 / kMinControlPeriod_s)) {
    const WinchParams& w = drive.winch_params;
    const double m_w = w.reflected_mass_kg();
    const double L = d0.kin.L.minCoeff(), inv_mu = 1.0 / m_w + inv_mass.maxCoeff();
    struct Term {
      double rate;
      std::string field, value;
    };
    const CableElasticity& e = drive.elasticity;
    const Term terms[] = {
        {std::sqrt(e.EA_N / L * inv_mu), "cable_EA_N", format_shortest(e.EA_N) + " N"},
        {e.damping_N_s / L * inv_mu, "cable_damping_N_s", format_shortest(e.damping_N_s) + " N s"},
        {w.reflected_viscous_N_s_per_m() / m_w, "winch.viscous_N_m_s",
         format_shortest(w.viscous_N_m_s) + " N m s"},
        {w.reflected_coulomb_N() / drive.coulomb_smoothing_m_s / m_w, "coulomb_smoothing_m_s",
         format_shortest(drive.coulomb_smoothing_m_s) + " m/s (winch.coulomb_N_m " +
             format_shortest(w.coulomb_N_m) + " N m)"},
        {std::sqrt(Kpj / m_w) + Kvj / m_w, "winch.inertia_kg_m2",
         format_shortest(w.inertia_kg_m2) + " kg m^2 (the joint gains on a reflected mass of " +
             format_shortest(m_w) + " kg)"}};
    const Term* big = &terms[0];
    for (const Term& t : terms)
      if (!(t.rate <= big->rate)) big = &t;
    throw ConfigError("plant: " + big->field + ": the fastest drive mode (" + format_g3(rate) +
                      " 1/s, mostly from " + big->field + " = " + big->value +
                      ") needs an RK4 step of " + format_g3(1.0 / rate) +
                      " s, below the floor of " + format_shortest(kMinControlPeriod_s) +
                      " s (docs/INPUT_LIMITS.md)");
  }
  if (rate > 0.0) dt = std::min(dt, 1.0 / rate);
  return dt;
}

// The step counts, checked as doubles before any cast: a float-to-integer conversion out of
// range is undefined behaviour.
void plan_steps(const Scenario& sc, double dt, SimPlan& p) {
  const SimOptions& o = sc.sim;
  constexpr double kMaxStepsPerSample = 1e9;
  const double max_steps = std::min(o.max_steps, kMaxStepsForced);
  // With sampled control an integer number of RK4 steps per sample period.
  p.h_s = dt;
  p.steps_per_sample = 1;
  if (o.sampled) {
    const double Ts = 1.0 / o.rate_hz;
    const double k = std::ceil(Ts / dt - 1e-9);
    if (!(k <= kMaxStepsPerSample))
      throw ConfigError("simulator: control.rate_hz: " + format_shortest(o.rate_hz) +
                        " Hz: the period 1/rate_hz = " + format_shortest(Ts) +
                        " s is more than 1e9 plant steps of dt_s = " + format_shortest(dt) + " s");
    p.steps_per_sample = std::max(1, static_cast<int>(k));
    p.h_s = Ts / p.steps_per_sample;
  }
  const double h = p.h_s, t_end = p.t_end_s;
  const double steps = std::ceil(t_end / h - 1e-9);
  if (!(steps <= max_steps))
    throw ConfigError("simulator: t_end_s: " + format_shortest(t_end) + " s" +
                      (o.t_end_s >= 0.0
                           ? std::string()
                           : " (the end of the trajectory " + sc.trajectory->describe() + ")") +
                      " at a step of " + format_shortest(h) + " s is " + format_shortest(steps) +
                      " steps, more than " + format_shortest(max_steps) +
                      (max_steps < kMaxStepsForced ? " (--force allows up to 1e12)" : ""));
  p.n_steps = static_cast<long>(steps);
  // A log interval longer than the run logs the first and the last step only.
  const double every = o.log_rate_hz > 0 ? std::round(1.0 / (o.log_rate_hz * h)) : 0.0;
  p.log_every =
      o.log_rate_hz > 0 ? std::max(1L, static_cast<long>(std::min(every, steps + 1.0))) : 0;
  constexpr double kMaxLogRows = 1e8;  // the log is kept in memory (~100 bytes a row per cable)
  if (p.log_every > 0 && steps / static_cast<double>(p.log_every) > kMaxLogRows)
    throw ConfigError("simulator: log_rate_hz: " + format_shortest(o.log_rate_hz) + " Hz over " +
                      format_shortest(t_end) +
                      " s is more than 1e8 log rows (lower the rate, or "
                      "run without a log)");
  // The internal force at kInternalForceRate_Hz (every step costs ~8 % of a run): the joint
  // loop's modes are near 100 Hz, so the max over 2 kHz samples is within a few % of it.
  p.force_every = std::max(1L, static_cast<long>(std::lround(1.0 / (kInternalForceRate_Hz * h))));
}

}  // namespace

SimPlan plan_simulation(const Scenario& sc) {
  check_scenario(sc);
  SimPlan p;
  const SimOptions& o = sc.sim;
  p.t_end_s = o.t_end_s >= 0.0 ? o.t_end_s : recommended_end_time_s(*sc.trajectory);
  p.drive = resolve_drive_model(*sc.plant_robot, sc.plant);
  const CableDrives drives(sc.plant_robot->num_cables(), p.drive);
  plan_steps(sc, drive_limited_step(sc, p.drive, drives), p);
  // gain_scale "auto": the rule of docs/MODEL.md §Stability at this run's rate. Continuous
  // control has no rate limit, so it keeps the configured gains.
  p.cfg = sc.controller;
  if (p.cfg.gain_scale_auto) {
    const double known = p.cfg.gain_scale_auto_known;
    p.cfg.gain_scale = !o.sampled             ? 1.0
                       : std::isfinite(known) ? known
                                              : auto_gain_scale(sc, o.rate_hz, p.cfg.gain_margin);
    p.cfg.gain_scale_auto = false;
  }
  if (o.linear_analysis && o.sampled) {
    Scenario fixed = sc;
    fixed.controller = p.cfg;
    const SampledAnalysis a = analyse_sampled(fixed, o.rate_hz);
    p.spectral_radius = a.spectral_radius;
    p.linear_analysis_untrusted = a.untrusted;
    p.linear_analysis_notes = a.notes;
  } else if (sc.controller.gain_scale_auto && o.sampled) {
    p.linear_analysis_notes = linearisation_notes(sc);
  }
  return p;
}

}  // namespace cdpr::detail
