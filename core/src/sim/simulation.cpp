#include "cdpr/sim/simulation.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "cdpr/dynamics/plant.hpp"
#include "cdpr/io/json_view.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/estimator.hpp"
#include "cdpr/sim/stability.hpp"
#include "cdpr/workspace/interference.hpp"
#include "measure.hpp"

namespace cdpr {

namespace {
constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kInternalForceRate_Hz = 2000.0;  // docs/MODEL.md §Metrics
}  // namespace

namespace {

// Internal force of a command (docs/MODEL.md §Metrics): |P d|, d = t_cmd - t_TD, P the
// orthogonal projector on null(W) of the true robot at `pose`. With W = -J^T,
// P d = d - J (J^T J)^-1 J^T d. Zero without evaluating anything when d = 0 (no joint term).
double internal_force_N(const RobotModel& truth, const Pose& pose, const ControlOutput& out,
                        KinematicsData& kin) {
  const VecM d = out.tensions_N - out.td_tensions_N;
  if ((d.array() == 0.0).all()) return 0.0;
  inverse_kinematics(truth, pose, kin);
  const Mat6 JtJ = kin.J.transpose() * kin.J;
  const Vec6 c = JtJ.ldlt().solve(kin.J.transpose() * d);
  const VecM d_null = d - kin.J * c;
  return d_null.norm();
}

}  // namespace

SimResult simulate(const Scenario& sc) {
  std::string why;
  if (!sc.sim.validate(&why)) throw ConfigError("simulator: " + why);
  if (!sc.controller.validate(&why)) throw ConfigError("controller: " + why);
  if (!sc.plant_robot || !sc.controller_robot || !sc.trajectory)
    throw ConfigError("scenario: robot, controller model and trajectory are required");
  if (sc.plant_robot->num_cables() != sc.controller_robot->num_cables())
    throw ConfigError("scenario: the controller's model and the plant have different cable counts");

  const auto wall0 = std::chrono::steady_clock::now();
  const RobotModel& truth = *sc.plant_robot;
  const SimOptions& o = sc.sim;
  const Trajectory& traj = *sc.trajectory;
  const int m = truth.num_cables();
  const double t_end = o.t_end_s >= 0.0 ? o.t_end_s : recommended_end_time_s(traj);
  const VecM& tmin_limit = sc.controller_robot->t_min_N();  // per cable

  // The drives (docs/MODEL.md §Elastic cables and winches). A winch adds the drum states, whose
  // fastest mode can need a shorter RK4 step than dt_s: the step is then chosen from it.
  const CableDrives drives(m, resolve_drive_model(truth, sc.plant));
  double dt = o.dt_s;
  if (drives.state_size() > 0) {
    Reference r0;
    traj.evaluate(0.0, r0);
    DynamicsData d0(truth);
    compute_dynamics(truth, sc.plant.cables, r0.pose, r0.twist, d0);
    const Eigen::LDLT<Mat6> ldlt(d0.M);
    VecM inv_mass(m);
    for (int i = 0; i < m; ++i) {
      const Vec6 Ji = d0.kin.J.row(i).transpose();
      inv_mass[i] = Ji.dot(ldlt.solve(Ji));
    }
    const double gs = sc.controller.gain_scale_auto ? 1.0 : sc.controller.gain_scale;
    const double rate =
        drives.fastest_rate(d0.kin.L, inv_mass, gs * sc.controller.Kpj, gs * sc.controller.Kvj);
    if (rate > 0.0) dt = std::min(dt, std::max(kMinControlPeriod_s, 1.0 / rate));
  }
  // Step size: with sampled control an integer number of RK4 steps per sample period.
  double h = dt;
  int steps_per_sample = 1;
  // The step counts are checked as doubles before any cast: a float-to-integer conversion
  // out of range is undefined behaviour.
  constexpr double kMaxStepsPerSample = 1e9;
  const double max_steps = std::min(o.max_steps, kMaxStepsForced);
  if (o.sampled) {
    const double Ts = 1.0 / o.rate_hz;
    const double k = std::ceil(Ts / dt - 1e-9);
    if (!(k <= kMaxStepsPerSample))
      throw ConfigError("simulator: control.rate_hz: " + format_shortest(o.rate_hz) +
                        " Hz: the period 1/rate_hz = " + format_shortest(Ts) +
                        " s is more than 1e9 plant steps of dt_s = " + format_shortest(dt) + " s");
    steps_per_sample = std::max(1, static_cast<int>(k));
    h = Ts / steps_per_sample;
  }
  const double steps = std::ceil(t_end / h - 1e-9);
  if (!(steps <= max_steps))
    throw ConfigError("simulator: t_end_s: " + format_shortest(t_end) + " s" +
                      (o.t_end_s >= 0.0 ? std::string()
                                        : " (the end of the trajectory " + traj.describe() + ")") +
                      " at a step of " + format_shortest(h) + " s is " + format_shortest(steps) +
                      " steps, more than " + format_shortest(max_steps) +
                      (max_steps < kMaxStepsForced ? " (--force allows up to 1e12)" : ""));
  const long n_steps = static_cast<long>(steps);
  // A log interval longer than the run logs the first and the last step only.
  const double every = o.log_rate_hz > 0 ? std::round(1.0 / (o.log_rate_hz * h)) : 0.0;
  const long log_every =
      o.log_rate_hz > 0 ? std::max(1L, static_cast<long>(std::min(every, steps + 1.0))) : 0;
  constexpr double kMaxLogRows = 1e8;  // the log is kept in memory (~100 bytes a row per cable)
  if (log_every > 0 && steps / static_cast<double>(log_every) > kMaxLogRows)
    throw ConfigError("simulator: log_rate_hz: " + format_shortest(o.log_rate_hz) + " Hz over " +
                      format_shortest(t_end) +
                      " s is more than 1e8 log rows (lower the rate, or "
                      "run without a log)");

  // gain_scale "auto": the rule of docs/MODEL.md §Stability at this run's rate. Continuous
  // control has no rate limit, so it keeps the configured gains.
  ControllerConfig cfg = sc.controller;
  if (cfg.gain_scale_auto) {
    cfg.gain_scale = o.sampled ? auto_gain_scale(sc, o.rate_hz, cfg.gain_margin) : 1.0;
    cfg.gain_scale_auto = false;
  }
  SimResult r;
  if (o.linear_analysis && o.sampled) {
    Scenario fixed = sc;
    fixed.controller = cfg;
    r.spectral_radius = analyse_sampled(fixed, o.rate_hz).spectral_radius;
  }
  Plant plant(truth, sc.plant.cables);
  const std::unique_ptr<Controller> ctrl = make_controller(*sc.controller_robot, cfg);
  {
    // A law with discrete-time parts (an observer) must be stable at the period it is called
    // with: the control period, or in continuous control the RK4 half step.
    const double period = o.sampled ? 1.0 / o.rate_hz : 0.5 * h;
    if (!ctrl->check_period(period, &why)) throw ConfigError("controller: " + why);
  }
  const std::unique_ptr<Disturbance> dist = make_disturbance(sc.plant.disturbance);
  DynamicsData dyn(truth);
  KinematicsData kin_meas(truth);
  KinematicsData kin_true(truth);  // the internal-force metric's
  KinematicsData kin_interference(truth);
  const InterferenceOptions interference_options =
      hull_interference_options(truth, o.interference_cable_radius_m);
  Measurement y;
  y.L.setZero(m);
  y.Ldot.setZero(m);
  // The pose estimator (docs/MODEL.md §State estimation) on the controller's model. In
  // continuous control the controller sees y_est, while y keeps the plant's exact state, which
  // the plant derivative reuses.
  const bool estimate = o.estimator == EstimatorKind::ForwardKinematics;
  PoseEstimator estimator(*sc.controller_robot, o);
  Measurement y_est = y;
  // Sampled control with a delay of d samples: a ring of the last d + 1 measurements.
  const int delay = o.sampled ? o.delay_samples : 0;
  std::vector<Measurement> ring(static_cast<std::size_t>(delay + 1), y);
  long sample_index = 0;
  // The reference at time t. A trajectory is a pure function of t: RK4 stages 2 and 3 share a
  // time, record() asks again for the step start, and the next step starts at this step's last
  // stage time whenever k h + h == (k + 1) h exactly. Three slots hold all of them.
  double ref_time[3] = {NAN, NAN, NAN};
  Reference ref_slot[3];
  int ref_next = 0;
  auto reference_at = [&](double t) -> const Reference& {
    for (int i = 0; i < 3; ++i)
      if (ref_time[i] == t) return ref_slot[i];
    Reference& slot = ref_slot[ref_next];
    traj.evaluate(t, slot);
    slot.t_s = t;
    ref_time[ref_next] = t;
    ref_next = (ref_next + 1) % 3;
    return slot;
  };
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);

  // Initial state: the reference at t = 0, offset by the given pose error.
  const Reference& ref0 = reference_at(0.0);
  const Reference ref_start = ref0;  // the slot may be reused
  estimator.reset(ref_start);
  PlantState s0;
  s0.p_world = ref0.pose.p_world + o.offset_position_m;
  s0.q_world_platform = Quat(exp_so3(o.offset_rotation_rad) * ref0.pose.R_world_platform);
  s0.v_world = ref0.twist.head<3>();
  s0.w_world = ref0.twist.tail<3>();
  StateVec x = pack(s0);

  VecM held = VecM::Zero(m);  // sampled control: the command between samples
  VecM applied = VecM::Zero(m);
  // The drives: the drum state z (empty with the ideal drive), the cable tensions, the motor
  // forces and the reference's cable acceleration the winch feeds forward.
  DriveStateVec z(drives.state_size());
  const bool winch = drives.state_size() > 0;
  VecM cable_tension = VecM::Zero(m), motor_force = VecM::Zero(m), lddot_ref = VecM::Zero(m);
  VecM tension_at_start = VecM::Zero(m), L_true(m), Ldot_true(m);
  KinematicsData kin_ff(*sc.controller_robot);
  Reference ref_ff;
  // lddot_ref at t: the second central difference (step 1e-4 s, error ~1e-8 relative) of the
  // controller model's cable lengths along the reference; what a drive computes from its
  // trajectory generator.
  auto update_feedforward = [&](double t) {
    if (!winch || !drives.model().inertia_feedforward) return;
    constexpr double kDelta = 1e-4;
    VecM Lm(m), Lp(m);
    traj.evaluate(t - kDelta, ref_ff);
    inverse_kinematics(*sc.controller_robot, ref_ff.pose, kin_ff);
    Lm = kin_ff.L;
    traj.evaluate(t + kDelta, ref_ff);
    inverse_kinematics(*sc.controller_robot, ref_ff.pose, kin_ff);
    Lp = kin_ff.L;
    inverse_kinematics(*sc.controller_robot, reference_at(t).pose, kin_ff);
    lddot_ref = (Lp - 2.0 * kin_ff.L + Lm) / (kDelta * kDelta);
  };
  // What the encoders read at (s, zs), after measure_exact filled y with the true lengths.
  auto read_encoders = [&](const DriveStateVec& zs) {
    if (drives.active()) drives.encoders(y.L, y.Ldot, applied, zs, y.L, y.Ldot);
  };
  ControlOutput first;  // the command at the start of each step, for the metrics
  // Continuous control measures with dyn.kin, which the plant derivative then reuses, and so
  // does the controller when its model is the plant's (one inverse kinematics per stage).
  if (!o.sampled) {
    y.kinematics = &dyn.kin;
    y.kinematics_model = &truth;
  }
  auto command_at = [&](double t, const StateVec& xs,
                        const DriveStateVec& zs) -> const ControlOutput& {
    const PlantState s = unpack(xs);
    detail::measure_exact(truth, s, dyn.kin, y);
    if (winch) {
      L_true = y.L;
      Ldot_true = y.Ldot;
    }
    read_encoders(zs);
    update_feedforward(t);
    if (!estimate) return ctrl->compute(y, reference_at(t));
    y_est.L = y.L;
    y_est.Ldot = y.Ldot;
    estimator.evaluate(y_est, s.pose());
    return ctrl->compute(y_est, reference_at(t));
  };
  auto apply = [&](const VecM& cmd) {
    applied = cmd;
    if (sc.plant.slack_cables) applied = applied.cwiseMax(0.0);
  };
  // Elastic cables start stretched by the distributed tensions of a first command, measured as
  // if they were not (one extra controller call at t = 0): the drums at rest relative to the
  // cables, and a stretch-compensated joint loop at equilibrium (its t_j is then 0).
  if (drives.active()) {
    if (winch) {
      const PlantState s = unpack(x);
      inverse_kinematics(truth, s.pose(), kin_meas);
      z << kin_meas.L, kin_meas.J * s.twist();
    }
    const ControlOutput& probe = command_at(0.0, x, z);
    apply(probe.td_tensions_N.size() == m ? probe.td_tensions_N : probe.tensions_N);
    if (winch) drives.initial_state(L_true, Ldot_true, applied, z);
    if (winch && drives.model().sag) drives.sag_initial_lengths(dyn.kin, applied, z);
    estimator.reset(ref_start);  // the run's statistics and warm start begin at k = 0
  }
  bool capture = false;  // the first RK4 stage of a step is the command at the step start
  auto rhs = [&](double t, const StateVec& xs, const DriveStateVec& zs, StateVec& dx,
                 DriveStateVec& dz) {
    const bool at_start = capture;
    if (!o.sampled) {
      const ControlOutput& out = command_at(t, xs, zs);
      if (capture) {
        first = out;
        capture = false;
      }
      apply(out.tensions_N);
    }
    if (drives.own_plant()) {
      // The cables pull with the tension of their stretch (or their catenary's end force); the
      // motors drive the drums.
      if (o.sampled) {
        const PlantState s = unpack(xs);
        plant.derivative(xs, s.pose(), s.twist(), zs, drives, applied, lddot_ref, dist->at(t), dyn,
                         dx, dz, cable_tension, motor_force, false);
      } else {  // command_at measured xs into y and dyn.kin
        plant.derivative(xs, y.pose, y.twist, zs, drives, applied, lddot_ref, dist->at(t), dyn, dx,
                         dz, cable_tension, motor_force, true);
      }
      if (at_start) {
        tension_at_start = cable_tension;
        capture = false;
      }
      return;
    }
    dz.resize(0);
    if (o.sampled)
      plant.derivative(xs, applied, dist->at(t), dyn, dx);
    else  // y holds xs's exact pose and twist, and dyn.kin its kinematics (command_at)
      plant.derivative(xs, y.pose, y.twist, applied, dist->at(t), dyn, dx, true);
  };

  Metrics& M = r.metrics;
  M.min_tension_N = INFINITY;
  M.max_tension_N = -INFINITY;
  Vec6 sum_sq = Vec6::Zero();
  double sum_p2 = 0.0, sum_r2 = 0.0, sum_f2 = 0.0, weight_total = 0.0;
  // The internal force at kInternalForceRate_Hz (every step costs ~8 % of a run): the joint
  // loop's modes are near 100 Hz, so the max over 2 kHz samples is within a few % of it.
  const long force_every =
      std::max(1L, static_cast<long>(std::lround(1.0 / (kInternalForceRate_Hz * h))));
  long force_samples = 0;
  if (log_every > 0) r.log.reserve(static_cast<std::size_t>(n_steps / log_every + 2));

  auto record = [&](long k, double t, const StateVec& xs, const ControlOutput& out) {
    const PlantState s = unpack(xs);
    if (o.check_interference) {
      SimResult::Interference& I = r.interference;
      inverse_kinematics(truth, s.pose(), kin_interference);
      const InterferenceResult ir =
          check_interference(truth, s.pose(), kin_interference, interference_options);
      ++I.checked;
      I.samples += ir.any();
      I.cable_cable_samples += ir.cable_cable > 0;
      I.cable_platform_samples += ir.cable_platform > 0;
      if (!(I.min_cable_distance_m <= ir.min_distance_m))  // NaN at the start
        I.min_cable_distance_m = ir.min_distance_m;
    }
    const Reference& ref_k = reference_at(t);
    const Vec6 e = pose_error(ref_k.pose, s.pose());
    // Trapezoid weights for the RMS integral over [0, t_end].
    const double wgt = (k == 0 || k == n_steps) ? 0.5 * h : h;
    Vec6 e_rep = e;
    e_rep.tail<3>() *= kRadToDeg;
    sum_sq += wgt * e_rep.cwiseAbs2();
    const double ep = e.head<3>().norm(), er = e.tail<3>().norm() * kRadToDeg;
    sum_p2 += wgt * ep * ep;
    sum_r2 += wgt * er * er;
    weight_total += wgt;
    M.max = M.max.cwiseMax(e_rep.cwiseAbs());
    M.max_position_m = std::max(M.max_position_m, ep);
    M.max_rotation_deg = std::max(M.max_rotation_deg, er);
    const double tmin_cmd = out.tensions_N.minCoeff();
    M.min_tension_N = std::min(M.min_tension_N, tmin_cmd);
    M.max_tension_N = std::max(M.max_tension_N, out.tensions_N.maxCoeff());
    bool below = false;  // some cable below its own t_min
    for (int i = 0; i < out.tensions_N.size(); ++i)
      below |= out.tensions_N[i] < tmin_limit[i] - kTensionTolerance_N;
    if (k < n_steps && below) M.time_below_min_s += h;
    if (k < n_steps && (out.flags & kTdInfeasible)) ++M.td_infeasible_steps;
    if (k % force_every == 0 || k == n_steps) {
      const double f_int = internal_force_N(truth, s.pose(), out, kin_true);
      sum_f2 += f_int * f_int;
      ++force_samples;
      M.max_internal_force_N = std::max(M.max_internal_force_N, f_int);
    }
    if (log_every > 0 && (k % log_every == 0 || k == n_steps)) {
      LogRow row;
      row.t_s = t;
      row.desired = ref_k.pose;
      row.actual = s.pose();
      row.error = e;
      inverse_kinematics(truth, row.actual, kin_meas);
      row.L_m = kin_meas.L;
      row.tensions_N = out.tensions_N;
      // The plant's clipping of the logged command (apply()); identification needs what acted.
      row.applied_tensions_N = drives.own_plant()      ? tension_at_start
                               : sc.plant.slack_cables ? VecM(out.tensions_N.cwiseMax(0.0))
                                                       : out.tensions_N;
      row.tension_clipped = (row.applied_tensions_N.array() != out.tensions_N.array()).any();
      row.flags = out.flags;
      r.log.push_back(row);
    }
    return e;
  };

  // Tail statistics for the stability class (docs/MODEL.md §Stability), at the control samples
  // (every step in continuous control), from the pose error record() computed.
  StabilityVerdict& V = r.stability;
  V.tail_start_s = (1.0 - kStabilityTailFraction) * t_end;
  V.tail_min_tension_N = INFINITY;
  Vec6 e_prev1 = Vec6::Zero(), e_prev2 = Vec6::Zero();
  int e_have = 0;
  double tail_e_p = 0, tail_e_r = 0, tail_d2_p = 0, tail_d2_r = 0;
  long tail_n = 0, tail_d2_n = 0;
  auto tail_sample = [&](double t, const Vec6& e, const ControlOutput& out) {
    if (t < V.tail_start_s - 1e-12) return;
    const double tmin = out.tensions_N.minCoeff();
    V.tail_min_tension_N = std::min(V.tail_min_tension_N, tmin);
    // Below the controllers' 1 uN tolerance: a distribution at a lower bound of 0 (CASPR's
    // robots) rounds to -1e-14 N, which is no slack cable.
    if (tmin < -kTensionTolerance_N) ++V.tail_negative_samples;
    tail_e_p += e.head<3>().squaredNorm();
    tail_e_r += e.tail<3>().squaredNorm();
    ++tail_n;
    if (e_have >= 2) {
      const Vec6 d2 = e - 2.0 * e_prev1 + e_prev2;
      tail_d2_p += d2.head<3>().squaredNorm();
      tail_d2_r += d2.tail<3>().squaredNorm();
      ++tail_d2_n;
    }
    e_prev2 = e_prev1;
    e_prev1 = e;
    e_have = std::min(e_have + 1, 2);
  };

  auto next_progress = wall0 + std::chrono::seconds(1);
  long k = 0;
  for (; k <= n_steps; ++k) {
    const double t = static_cast<double>(k) * h;
    // The command at the step start: sampled control takes a new (noisy) sample here.
    if (o.sampled) {
      if (k % steps_per_sample == 0) {
        const PlantState s = unpack(x);
        detail::measure_exact(truth, s, kin_meas, y);
        read_encoders(z);
        if (o.noise_position_m > 0)
          for (int a = 0; a < 3; ++a) y.pose.p_world[a] += o.noise_position_m * gauss(rng);
        if (o.noise_rotation_rad > 0) {
          const Vec3 dphi(gauss(rng), gauss(rng), gauss(rng));
          y.pose.R_world_platform = exp_so3(o.noise_rotation_rad * dphi) * y.pose.R_world_platform;
        }
        for (int i = 0; i < m; ++i) {
          if (o.noise_length_m > 0) y.L[i] += o.noise_length_m * gauss(rng);
          if (o.encoder_resolution_m > 0)
            y.L[i] = o.encoder_resolution_m * std::round(y.L[i] / o.encoder_resolution_m);
        }
        if (estimate) estimator.sample(y, s.pose());
        const std::size_t slots = ring.size();
        ring[static_cast<std::size_t>(sample_index) % slots] = y;
        const long seen = std::max(0L, sample_index - delay);  // before d samples: the first
        ++sample_index;
        update_feedforward(t);
        first = ctrl->compute(ring[static_cast<std::size_t>(seen) % slots], reference_at(t));
        held = first.tensions_N;
        apply(held);
      }
    }
    const StateVec x_prev = x;
    if (k < n_steps) {
      capture = true;
      rk4_step(x, z, t, h, rhs);
    } else if (!o.sampled) {
      first = command_at(t, x_prev, z);
    }
    const Vec6 e = record(k, t, x_prev, first);
    const double ep = e.head<3>().norm(), er = e.tail<3>().norm();
    if (!o.sampled || k % steps_per_sample == 0) tail_sample(t, e, first);
    if (drives.failed()) {  // a sagging cable without equilibrium: no physics to go on with
      r.status = RunStatus::Diverged;
      r.t_diverged_s = t;
      r.diverged_reason = DivergenceReason::NoCableEquilibrium;
      break;
    }
    if (!x_prev.allFinite() || !std::isfinite(ep) || !std::isfinite(er) ||
        ep > o.diverge_position_m || er > o.diverge_rotation_rad) {
      r.status = RunStatus::Diverged;
      r.t_diverged_s = t;
      r.diverged_reason = !x_prev.allFinite() || !std::isfinite(ep)
                              ? DivergenceReason::NonFiniteState
                          : ep > o.diverge_position_m ? DivergenceReason::PositionBound
                                                      : DivergenceReason::RotationBound;
      break;
    }
    if (o.progress && (k & 1023) == 0 && std::chrono::steady_clock::now() > next_progress) {
      std::fprintf(stderr, "\rsimulate: %5.1f%% (t = %.3f s of %.3f s)",
                   100.0 * static_cast<double>(k) / static_cast<double>(n_steps), t, t_end);
      next_progress += std::chrono::seconds(1);
    }
  }
  if (o.progress) std::fprintf(stderr, "\rsimulate: 100.0%%%30s\n", "");
  r.steps = std::min(k, n_steps);
  M.simulated_s = static_cast<double>(r.steps) * h;
  if (weight_total > 0) {
    M.rms = (sum_sq / weight_total).cwiseSqrt();
    M.rms_position_m = std::sqrt(sum_p2 / weight_total);
    M.rms_rotation_deg = std::sqrt(sum_r2 / weight_total);
  }
  r.plant_step_s = h;
  r.substeps_per_sample = steps_per_sample;
  r.gain_scale = cfg.gain_scale;
  if (estimate) r.estimator = estimator.stats();
  // The class.
  if (tail_n > 0) {
    V.tail_rms_position_m = std::sqrt(tail_e_p / static_cast<double>(tail_n));
    V.tail_rms_rotation_rad = std::sqrt(tail_e_r / static_cast<double>(tail_n));
  }
  if (tail_d2_n > 0) {
    // An error below 1e-12 (m, rad) has no oscillation worth the name (exact tracking).
    auto ratio = [&](double d2_sum, double rms) {
      const double d2 = std::sqrt(d2_sum / static_cast<double>(tail_d2_n));
      return rms > 1e-12 ? d2 / rms : 0.0;
    };
    V.oscillation_position = ratio(tail_d2_p, V.tail_rms_position_m);
    V.oscillation_rotation = ratio(tail_d2_r, V.tail_rms_rotation_rad);
  }
  if (!std::isfinite(V.tail_min_tension_N)) V.tail_min_tension_N = 0.0;
  char reason_buf[160];
  if (r.status == RunStatus::Diverged) {
    V.cls = StabilityClass::Diverged;
    V.reason = to_string(r.diverged_reason);
  } else if (V.tail_negative_samples > 0) {
    V.cls = StabilityClass::LimitCycle;
    std::snprintf(reason_buf, sizeof reason_buf,
                  "commanded tension down to %.4g N in %ld tail samples", V.tail_min_tension_N,
                  V.tail_negative_samples);
    V.reason = reason_buf;
  } else if (tail_d2_n >= 8 &&
             std::max(V.oscillation_position, V.oscillation_rotation) > kOscillationRatio) {
    V.cls = StabilityClass::LimitCycle;
    std::snprintf(reason_buf, sizeof reason_buf,
                  "high-frequency oscillation (second-difference ratio %.3g position, %.3g "
                  "rotation)",
                  V.oscillation_position, V.oscillation_rotation);
    V.reason = reason_buf;
  }
  if (force_samples > 0)
    M.rms_internal_force_N = std::sqrt(sum_f2 / static_cast<double>(force_samples));
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace cdpr
