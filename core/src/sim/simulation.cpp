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
#include "cdpr/model/so3.hpp"

namespace cdpr {

namespace {
constexpr double kRadToDeg = 180.0 / M_PI;
}

const char* to_string(RunStatus s) { return s == RunStatus::Ok ? "ok" : "diverged"; }

Disturbance::Disturbance(const DisturbanceConfig& c) : c_(c) {
  if (c_.type != DisturbanceConfig::Type::Random) return;
  std::mt19937_64 rng(c_.seed);
  std::uniform_real_distribution<double> uf(0.0, 1.0);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < kComponents; ++j) {
      freq_[k][j] = c_.bandwidth_hz * (1.0 - uf(rng));  // (0, bandwidth]
      phase_[k][j] = 2.0 * M_PI * uf(rng);
    }
}

Vec6 Disturbance::at(double t) const {
  switch (c_.type) {
    case DisturbanceConfig::Type::None:
      return Vec6::Zero();
    case DisturbanceConfig::Type::Constant:
      return c_.amplitude;
    case DisturbanceConfig::Type::Sine:
      return c_.amplitude * std::sin(2.0 * M_PI * c_.frequency_hz * t);
    case DisturbanceConfig::Type::Step:
      return t >= c_.start_s ? c_.amplitude : Vec6::Zero();
    case DisturbanceConfig::Type::Random: {
      // Each sinusoid has RMS 1/sqrt(2); sqrt(2 / K) scales the sum to RMS 1.
      const double scale = std::sqrt(2.0 / kComponents);
      Vec6 w;
      for (int k = 0; k < 6; ++k) {
        double s = 0.0;
        for (int j = 0; j < kComponents; ++j)
          s += std::sin(2.0 * M_PI * freq_[k][j] * t + phase_[k][j]);
        w[k] = c_.amplitude[k] * scale * s;
      }
      return w;
    }
  }
  return Vec6::Zero();
}

bool SimOptions::validate(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return fail("dt_s: expected a positive step");
  if (!std::isfinite(t_end_s)) return fail("t_end_s: expected a finite time");
  if (sampled && !(rate_hz > 0.0 && std::isfinite(rate_hz)))
    return fail("control.rate_hz: expected a positive rate");
  for (double v : {noise_length_m, noise_position_m, noise_rotation_rad, encoder_resolution_m})
    if (!(v >= 0.0) || !std::isfinite(v)) return fail("control: noise and resolution must be >= 0");
  if (!sampled && (noise_length_m > 0 || noise_position_m > 0 || noise_rotation_rad > 0 ||
                   encoder_resolution_m > 0))
    return fail(
        "control: measurement noise and quantisation need \"mode\": \"sampled\" (a continuous "
        "controller evaluated at every RK4 stage cannot see a fresh noise sample per stage)");
  if (!(diverge_position_m > 0.0) || !(diverge_rotation_rad > 0.0))
    return fail("divergence: expected positive bounds");
  if (!offset_position_m.allFinite() || !offset_rotation_rad.allFinite())
    return fail("initial_offset: expected finite numbers");
  return true;
}

void write_file_atomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(tmp + ": cannot open for writing");
    out << content;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw std::runtime_error(tmp + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot replace: " + ec.message());
  }
}

namespace {

// What the encoders and the pose sensor report from the true state.
void measure_exact(const RobotModel& truth, const PlantState& s, KinematicsData& kin,
                   Measurement& y) {
  y.pose = s.pose();
  y.twist = s.twist();
  inverse_kinematics(truth, y.pose, kin);
  y.L = kin.L;
  y.Ldot.noalias() = kin.J * y.twist;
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
  const double tmin_limit = sc.controller_robot->t_min_N();

  // Step size: with sampled control an integer number of RK4 steps per sample period.
  double h = o.dt_s;
  int steps_per_sample = 1;
  if (o.sampled) {
    const double Ts = 1.0 / o.rate_hz;
    steps_per_sample = std::max(1, static_cast<int>(std::ceil(Ts / o.dt_s - 1e-9)));
    h = Ts / steps_per_sample;
  }
  const long n_steps = static_cast<long>(std::ceil(t_end / h - 1e-9));
  const long log_every =
      o.log_rate_hz > 0 ? std::max(1L, static_cast<long>(std::lround(1.0 / (o.log_rate_hz * h))))
                        : 0;

  Plant plant(truth, sc.plant.cables);
  Controller ctrl(*sc.controller_robot, sc.controller);
  const Disturbance dist(sc.plant.disturbance);
  DynamicsData dyn(truth);
  KinematicsData kin_meas(truth);
  Measurement y;
  y.L.setZero(m);
  y.Ldot.setZero(m);
  Reference ref;
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);

  // Initial state: the reference at t = 0, offset by the given pose error.
  traj.evaluate(0.0, ref);
  PlantState s0;
  s0.p_world = ref.pose.p_world + o.offset_position_m;
  s0.q_world_platform = Quat(exp_so3(o.offset_rotation_rad) * ref.pose.R_world_platform);
  s0.v_world = ref.twist.head<3>();
  s0.w_world = ref.twist.tail<3>();
  StateVec x = pack(s0);

  VecM held = VecM::Zero(m);  // sampled control: the command between samples
  VecM applied(m);
  ControlOutput first;  // the command at the start of each step, for the metrics
  // Continuous control measures with dyn.kin, which the plant derivative then reuses.
  auto command_at = [&](double t, const StateVec& xs) -> const ControlOutput& {
    const PlantState s = unpack(xs);
    measure_exact(truth, s, dyn.kin, y);
    traj.evaluate(t, ref);
    return ctrl.compute(y, ref);
  };
  auto apply = [&](const VecM& cmd) {
    applied = cmd;
    if (sc.plant.slack_cables) applied = applied.cwiseMax(0.0);
  };
  bool capture = false;  // the first RK4 stage of a step is the command at the step start
  auto rhs = [&](double t, const StateVec& xs, StateVec& dx) {
    if (!o.sampled) {
      const ControlOutput& out = command_at(t, xs);
      if (capture) {
        first = out;
        capture = false;
      }
      apply(out.tensions_N);
    }
    plant.derivative(xs, applied, dist.at(t), dyn, dx, /*kinematics_ready=*/!o.sampled);
  };

  SimResult r;
  Metrics& M = r.metrics;
  M.min_tension_N = INFINITY;
  M.max_tension_N = -INFINITY;
  Vec6 sum_sq = Vec6::Zero();
  double sum_p2 = 0.0, sum_r2 = 0.0, weight_total = 0.0;
  if (log_every > 0) r.log.reserve(static_cast<std::size_t>(n_steps / log_every + 2));

  auto record = [&](long k, double t, const StateVec& xs, const ControlOutput& out) {
    const PlantState s = unpack(xs);
    traj.evaluate(t, ref);
    const Vec6 e = pose_error(ref.pose, s.pose());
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
    if (k < n_steps && tmin_cmd < tmin_limit - kTensionTolerance_N) M.time_below_min_s += h;
    if (k < n_steps && (out.flags & kTdInfeasible)) ++M.td_infeasible_steps;
    if (log_every > 0 && (k % log_every == 0 || k == n_steps)) {
      LogRow row;
      row.t_s = t;
      row.desired = ref.pose;
      row.actual = s.pose();
      row.error = e;
      inverse_kinematics(truth, row.actual, kin_meas);
      row.L_m = kin_meas.L;
      row.tensions_N = out.tensions_N;
      row.flags = out.flags;
      r.log.push_back(row);
    }
    return std::make_pair(ep, e.tail<3>().norm());
  };

  auto next_progress = wall0 + std::chrono::seconds(1);
  long k = 0;
  for (; k <= n_steps; ++k) {
    const double t = static_cast<double>(k) * h;
    // The command at the step start: sampled control takes a new (noisy) sample here.
    if (o.sampled) {
      if (k % steps_per_sample == 0) {
        const PlantState s = unpack(x);
        measure_exact(truth, s, kin_meas, y);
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
        traj.evaluate(t, ref);
        first = ctrl.compute(y, ref);
        held = first.tensions_N;
        apply(held);
      }
    }
    const StateVec x_prev = x;
    if (k < n_steps) {
      capture = true;
      rk4_step(x, t, h, rhs);
    } else if (!o.sampled) {
      first = command_at(t, x_prev);
    }
    const auto [ep, er] = record(k, t, x_prev, first);
    if (!x_prev.allFinite() || !std::isfinite(ep) || !std::isfinite(er) ||
        ep > o.diverge_position_m || er > o.diverge_rotation_rad) {
      r.status = RunStatus::Diverged;
      r.t_diverged_s = t;
      r.diverged_reason = !x_prev.allFinite() || !std::isfinite(ep) ? "non-finite state"
                          : ep > o.diverge_position_m               ? "position error above bound"
                                                                    : "rotation error above bound";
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
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

void write_log_csv(const SimResult& r, int m, const std::string& path) {
  std::ostringstream os;
  os.precision(10);
  os << "t_s,xd_m,yd_m,zd_m,qwd,qxd,qyd,qzd,x_m,y_m,z_m,qw,qx,qy,qz,"
        "ex_m,ey_m,ez_m,erx_deg,ery_deg,erz_deg";
  for (int i = 1; i <= m; ++i) os << ",L" << i << "_m";
  for (int i = 1; i <= m; ++i) os << ",t" << i << "_N";
  os << ",flags\n";
  for (const LogRow& row : r.log) {
    const Quat qd(row.desired.R_world_platform), qa(row.actual.R_world_platform);
    os << row.t_s;
    for (int a = 0; a < 3; ++a) os << ',' << row.desired.p_world[a];
    os << ',' << qd.w() << ',' << qd.x() << ',' << qd.y() << ',' << qd.z();
    for (int a = 0; a < 3; ++a) os << ',' << row.actual.p_world[a];
    os << ',' << qa.w() << ',' << qa.x() << ',' << qa.y() << ',' << qa.z();
    for (int a = 0; a < 6; ++a) os << ',' << (a < 3 ? row.error[a] : row.error[a] * kRadToDeg);
    for (int i = 0; i < m; ++i) os << ',' << row.L_m[i];
    for (int i = 0; i < m; ++i) os << ',' << row.tensions_N[i];
    os << ',' << row.flags << '\n';
  }
  write_file_atomic(path, os.str());
}

nlohmann::json metrics_to_json(const SimResult& r) {
  const Metrics& M = r.metrics;
  auto v6 = [](const Vec6& v) {
    nlohmann::json j;
    const char* names[6] = {"x_m", "y_m", "z_m", "theta_x_deg", "theta_y_deg", "theta_z_deg"};
    for (int k = 0; k < 6; ++k) j[names[k]] = v[k];
    return j;
  };
  nlohmann::json j;
  j["status"] = to_string(r.status);
  if (r.status == RunStatus::Diverged) {
    j["t_diverged_s"] = r.t_diverged_s;
    j["diverged_reason"] = r.diverged_reason;
  }
  j["rms"] = v6(M.rms);
  j["max"] = v6(M.max);
  j["rms"]["position_m"] = M.rms_position_m;
  j["rms"]["rotation_deg"] = M.rms_rotation_deg;
  j["max"]["position_m"] = M.max_position_m;
  j["max"]["rotation_deg"] = M.max_rotation_deg;
  j["min_tension_N"] = M.min_tension_N;
  j["max_tension_N"] = M.max_tension_N;
  j["time_below_min_s"] = M.time_below_min_s;
  j["td_infeasible_steps"] = M.td_infeasible_steps;
  j["simulated_s"] = M.simulated_s;
  j["steps"] = r.steps;
  j["wall_s"] = r.wall_s;
  return j;
}

}  // namespace cdpr
