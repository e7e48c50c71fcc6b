// Linearised sampled-data and continuous stability (docs/MODEL.md §Stability).
//
// The simple case, derived so the numerical boundary can be checked (tests/test_stability.cpp):
// a mass m under a PD force u = -K_p x - K_v v held over T (ZOH) has the exact one-period map
//   [x'; v'] = [[1 - a, T (1 - b/2)], [-K_p T/m, 1 - b]] [x; v],  a = K_p T^2/(2m), b = K_v T/m,
// with trace 2 - a - b and determinant 1 + a - b. Jury's conditions for both roots inside the
// unit circle: 1 - tr + det = 2a > 0 (always), 1 + tr + det = 4 - 2b > 0, i.e. T < 2m/K_v, and
// |det| < 1, i.e. a < b, i.e. T < 2K_v/K_p. So T* = min(2m/K_v, 2K_v/K_p): for the paper's
// ratio K_v/K_p = 0.1 s the damping bound 2m/K_v is the one that binds, and the unstable root
// leaves through z = -1 (an oscillation at the Nyquist frequency). A rotation with inertia I
// is the same with m -> I.
#include "cdpr/sim/stability.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "cdpr/dynamics/plant.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/so3.hpp"
#include "measure.hpp"
#include "sim_plan.hpp"
#include "simulator_run.hpp"

namespace cdpr {

namespace {

constexpr int kN = 12;  // dp, dphi, v, w

ControllerConfig analysed_config(const Scenario& sc, const StabilityOptions& opt) {
  ControllerConfig c = sc.controller;
  if (c.gain_scale_auto) {
    // The gains the rule gives at the scenario's own rate: what a run of it would use.
    c.gain_scale = auto_gain_scale(sc, sc.sim.rate_hz, c.gain_margin, opt);
    c.gain_scale_auto = false;
  }
  c.gain_scale *= opt.gain_scale;
  return c;
}

// Checked as a double before the cast: a float-to-int conversion out of range is undefined
// behaviour (a rate of 1e-5 Hz at 5e-5 s is 2e9 steps a period).
int substeps_for(double period_s, double h_max_s) {
  constexpr double kMaxSubsteps = 1e8;  // ~150 s of RK4 steps for one period map
  const double k = std::ceil(period_s / h_max_s - 1e-9);
  if (!(k <= kMaxSubsteps))
    throw ConfigError("stability: rate_hz: " + format_shortest(1.0 / period_s) +
                      " Hz: the period is more than 1e8 plant steps of simulator.dt_s = " +
                      format_shortest(h_max_s) + " s");
  return std::max(1, static_cast<int>(k));
}

void check_rate(double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw ConfigError("stability: rate_hz: expected a positive rate, got " +
                      format_shortest(rate_hz));
  if (1.0 / rate_hz < kMinControlPeriod_s)
    throw ConfigError("stability: rate_hz: the period 1/rate is below " +
                      format_shortest(kMinControlPeriod_s) + " s, got " + format_shortest(rate_hz) +
                      " Hz");
}

// The closed loop about one frozen reference, in the 12 error coordinates.
class Loop {
 public:
  Loop(const Scenario& sc, const ControllerConfig& cfg)
      : truth_(*sc.plant_robot),
        plant_(truth_, sc.plant.cables),
        ctrl_(make_controller(*sc.controller_robot, cfg)),
        dyn_(truth_),
        kin_(truth_),
        slack_(sc.plant.slack_cables) {
    y_.L.setZero(truth_.num_cables());
    y_.Ldot.setZero(truth_.num_cables());
    u_.setZero(truth_.num_cables());
  }

  void freeze(const FrozenPose& f) {
    ref_ = Reference{};
    ref_.pose = f.pose;
    ref_.t_s = f.t_s;
  }

  StateVec state_of(const double* d) const {
    PlantState s;
    s.p_world = ref_.pose.p_world + Vec3(d[0], d[1], d[2]);
    s.q_world_platform = Quat(exp_so3(Vec3(d[3], d[4], d[5])) * ref_.pose.R_world_platform);
    s.v_world = Vec3(d[6], d[7], d[8]);
    s.w_world = Vec3(d[9], d[10], d[11]);
    return pack(s);
  }
  void coords_of(const StateVec& x, double* d) const {
    const PlantState s = unpack(x);
    const Vec3 dp = s.p_world - ref_.pose.p_world;
    const Vec3 dphi =
        log_so3(s.q_world_platform.toRotationMatrix() * ref_.pose.R_world_platform.transpose());
    for (int a = 0; a < 3; ++a) {
      d[a] = dp[a];
      d[3 + a] = dphi[a];
      d[6 + a] = s.v_world[a];
      d[9 + a] = s.w_world[a];
    }
  }

  // The command the controller computes from an exact measurement of `x`.
  const VecM& command(const StateVec& x) {
    detail::measure_exact(truth_, unpack(x), kin_, y_);
    ctrl_->reset();
    u_ = ctrl_->compute(y_, ref_).tensions_N;
    if (slack_) u_ = u_.cwiseMax(0.0);
    return u_;
  }

  // x after `k` RK4 steps of h under the held tensions u (no disturbance).
  void advance(StateVec& x, const VecM& u, int k, double h) {
    const Vec6 no_disturbance = Vec6::Zero();
    auto rhs = [&](double, const StateVec& xs, StateVec& dx) {
      plant_.derivative(xs, u, no_disturbance, dyn_, dx);
    };
    for (int i = 0; i < k; ++i) rk4_step(x, 0.0, h, rhs);
  }

  // d/dt of the 12 coordinates at `x` under continuous control. dphi/dt = J_l(dphi)^-1 w,
  // which equals w to first order about dphi = 0: the linearisation needs no more.
  void continuous_rate(const StateVec& x, double* dd) {
    const VecM& u = command(x);
    StateVec dx;
    plant_.derivative(x, u, Vec6::Zero(), dyn_, dx);
    for (int a = 0; a < 3; ++a) {
      dd[a] = x[7 + a];
      dd[3 + a] = x[10 + a];
      dd[6 + a] = dx[7 + a];
      dd[9 + a] = dx[10 + a];
    }
  }

  double platform_radius_m() const {
    const Mat3M& b = truth_.platform_anchors();
    double r = 0.0;
    for (int i = 0; i < b.cols(); ++i) r += b.col(i).norm();
    return b.cols() > 0 && r > 0 ? r / static_cast<double>(b.cols()) : 1.0;
  }

 private:
  const RobotModel& truth_;
  Plant plant_;
  std::unique_ptr<Controller> ctrl_;
  DynamicsData dyn_;
  KinematicsData kin_;
  Measurement y_;
  Reference ref_;
  VecM u_;
  bool slack_;
};

// The one-period map of the delayed loop, z = [x_k, x_{k-1}, .., x_{k-d}] (each 12 coordinates):
// u_k = C(x_{k-d}), x_{k+1} = Phi(x_k, u_k), z' = [x_{k+1}, x_k, .., x_{k-d+1}].
void period_map(Loop& loop, const Eigen::VectorXd& z, int delay, int k, double h,
                Eigen::VectorXd& out) {
  StateVec x = loop.state_of(z.data());
  const StateVec x_meas = loop.state_of(z.data() + kN * delay);
  const VecM u = loop.command(x_meas);
  loop.advance(x, u, k, h);
  out.resize(z.size());
  loop.coords_of(x, out.data());
  for (int j = 0; j < delay; ++j) out.segment<kN>(kN * (j + 1)) = z.segment<kN>(kN * j);
}

// The eigenvalue of largest modulus of A and the DOF its mode moves most. Eigenvalues only (the
// Schur vectors are not accumulated: the same QR sweeps, some 2 to 3 times cheaper at n = 88),
// then that one eigenvector by inverse iteration, (A - sigma I) v = b with sigma a hair off the
// eigenvalue: two solves of one complex LU.
Mode dominant_mode(const Eigen::MatrixXd& A, double period_s, double radius_m) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  const auto& ev = es.eigenvalues();
  int best = 0;
  for (int i = 1; i < ev.size(); ++i)
    if (std::abs(ev[i]) > std::abs(ev[best])) best = i;
  Mode m;
  m.z = ev[best];
  m.frequency_hz = std::abs(std::arg(m.z)) / (2.0 * M_PI * period_s);
  const Eigen::Index n = A.rows();
  Eigen::MatrixXcd M = A.cast<std::complex<double>>();
  const std::complex<double> sigma = m.z * (1.0 + 1e-10) + 1e-12;
  M.diagonal().array() -= sigma;
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
  Eigen::VectorXcd v = Eigen::VectorXcd::Ones(n);
  for (int it = 0; it < 2; ++it) {
    v = lu.solve(v);
    const double nv = v.norm();
    if (!(nv > 0.0) || !std::isfinite(nv)) break;
    v /= nv;
  }
  // The DOF that moves most, a rotation counted as the motion it gives an anchor at the mean
  // platform radius (so metres compare with metres).
  double big = -1.0;
  for (int a = 0; a < 6 && a < n; ++a) {
    const double mag = std::abs(v[a]) * (a < 3 ? 1.0 : radius_m);
    if (mag > big) {
      big = mag;
      m.dof = a;
    }
  }
  return m;
}

struct PoseResult {
  double rho = 0.0;
  Mode mode;
  /// The distribution's active set (or the guard) switches within the differences' step: the
  /// map has a kink at the operating point, and this pose gives no verdict.
  bool switching = false;
};

PoseResult analyse_pose(Loop& loop, const FrozenPose& f, double period_s, int k, int delay,
                        double eps, double radius_m) {
  loop.freeze(f);
  const int n = kN * (1 + delay);
  Eigen::MatrixXd A(n, n);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n), fp, fm;
  const double h = period_s / k;
  for (int j = 0; j < n; ++j) {
    z[j] = eps;
    period_map(loop, z, delay, k, h, fp);
    z[j] = -eps;
    period_map(loop, z, delay, k, h, fm);
    z[j] = 0.0;
    A.col(j) = (fp - fm) / (2.0 * eps);
  }
  if (!A.allFinite()) return {std::numeric_limits<double>::infinity(), Mode{}};
  PoseResult r;
  r.mode = dominant_mode(A, period_s, radius_m);
  r.rho = std::abs(r.mode.z);
  return r;
}

// --- The whole loop (docs/MODEL.md §Whole-loop stability) ---

// What makes a linearisation of this loop meaningless whatever the pose: empty if none.
std::string static_limit(const Scenario& sc, const ControllerConfig& cfg,
                         const std::vector<FrozenPose>& poses) {
  const DriveModel drive = resolve_drive_model(*sc.plant_robot, sc.plant);
  if (drive.sag)
    return "the catenary (sagging) cable model: its cable forces come from an iterative "
           "equilibrium per cable, which central differences do not linearise reliably";
  if (cfg.tension_distribution == "rate_limited")
    return "controller.tension_distribution \"rate_limited\" carries the last tensions from call "
           "to "
           "call and switches its limit on and off";
  const double q = sc.sim.encoder_resolution_m;
  if (q > 0.0) {
    // The largest change of a cable length along the path: quantisation is "small" below 1e-3
    // of it, where the quantiser is close to a unit gain plus noise.
    KinematicsData kin(*sc.plant_robot);
    inverse_kinematics(*sc.plant_robot, poses.front().pose, kin);
    const VecM L0 = kin.L;
    double excursion = 0.0;
    for (const FrozenPose& f : poses) {
      inverse_kinematics(*sc.plant_robot, f.pose, kin);
      excursion = std::max(excursion, (kin.L - L0).cwiseAbs().maxCoeff());
    }
    if (!(q <= 1e-3 * excursion))
      return "simulator.encoder_resolution_m " + format_shortest(q) +
             " m is large against the motion (the cables' largest length change along the path "
             "is " +
             format_shortest(excursion) + " m; a linearisation needs a quantum below 1e-3 of it)";
  }
  return {};
}

// The frozen run: the scenario held at one pose of its path at `rate_hz`, without noise,
// quantisation, disturbance, initial offset or metrics of interest.
Scenario frozen_scenario(const Scenario& sc, const ControllerConfig& cfg, const FrozenPose& f,
                         double rate_hz, int delay) {
  Scenario fz = sc;
  fz.controller = cfg;
  fz.trajectory = make_hold(f.pose, 0.0);
  fz.plant.disturbance = DisturbanceSpec{};
  SimOptions& o = fz.sim;
  o.sampled = true;
  o.rate_hz = rate_hz;
  o.delay_samples = delay;
  o.t_end_s = 3.0 / rate_hz;
  o.log_rate_hz = 0.0;
  o.noise_length_m = o.noise_position_m = o.noise_rotation_rad = 0.0;
  o.encoder_resolution_m = 0.0;
  o.offset_position_m.setZero();
  o.offset_rotation_rad.setZero();
  o.linear_analysis = false;
  o.progress = false;
  o.check_interference = false;
  return fz;
}

// The command's discrete signature: which cables the distribution put on a bound, whether it was
// feasible, and with a tension guard whether the guard acted (the bound flags after t_j). A
// linearisation is only valid where it does not change. Without a guard the bound flags only
// report, and the command is smooth through them.
std::uint64_t td_signature(const ControlOutput& out, const TensionBounds& b, bool guard) {
  std::uint64_t s = out.flags & (kTdInfeasible | kTdDegenerate | kGuardInfeasible);
  if (guard) s |= out.flags & (kBelowMin | kAboveMax);
  const VecM& t = out.td_tensions_N;
  for (Eigen::Index i = 0; i < t.size() && i < b.lo.size(); ++i) {
    const double tol = 1e-9 * (1.0 + std::abs(b.lo[i]) + std::abs(b.hi[i]));
    if (std::abs(t[i] - b.lo[i]) <= tol) s |= std::uint64_t{1} << (8 + i);
    if (std::abs(t[i] - b.hi[i]) <= tol) s |= std::uint64_t{1} << (8 + kMaxCables + i);
  }
  return s;
}

PoseResult analyse_pose_whole(const Scenario& sc, const ControllerConfig& cfg, const FrozenPose& f,
                              double rate_hz, int delay, double eps, double radius_m,
                              std::string& untrusted, int& states,
                              LoopLinearisation* out = nullptr) {
  const Scenario fz = frozen_scenario(sc, cfg, f, rate_hz, delay);
  const detail::SimPlan plan = detail::plan_simulation(fz);
  detail::SimRun run(fz, plan);
  run.prime_for_analysis();
  const int n = run.loop_state_size();
  states = n;
  Eigen::VectorXd z0(n);
  run.save_loop_state(f.pose, z0.data());
  if (out) {
    out->z0 = z0;
    int offset = 0;
    for (const auto& [name, size] : run.loop_state_blocks()) {
      out->blocks.push_back({name, offset, size});
      offset += size;
    }
  }
  // Slack at the operating point: the clipping max(0, u) has a kink there.
  if (sc.plant.slack_cables && run.held.size() > 0 && run.held.minCoeff() < 0.0) {
    Eigen::Index i = 0;
    run.held.minCoeff(&i);
    untrusted = "cable " + std::to_string(i + 1) + " (cables[" + std::to_string(i) +
                "]) is slack at the operating point (commanded " + format_shortest(run.held[i]) +
                " N): the clipping to 0 has a kink there";
    return {};
  }
  const TensionBounds& bounds = sc.controller_robot->tension_bounds();
  const bool guard = cfg.guard != TensionGuard::None;
  // A step relative to each coordinate's size: the drums' lengths are metres, not offsets.
  Eigen::VectorXd scale(n);
  for (int j = 0; j < n; ++j) scale[j] = std::max(1.0, std::abs(z0[j]));
  const auto signature_at = [&](const Eigen::VectorXd& zc) {
    run.load_loop_state(f.pose, zc.data());
    run.period_map();
    return td_signature(run.first, bounds, guard);
  };
  // The central-difference Jacobian about zc with steps step * scale; false if the signature
  // changes within them (a kink of the distribution or the guard). The columns are independent
  // (load_loop_state resets the controller, its distribution workspace and warm start included),
  // so they are shared among threads, each with its own run: the same bits on any thread count.
  // Inside a parallel region (a study's runs, the validation's combinations) it stays serial.
  Eigen::MatrixXd A(n, n);
  int threads = 1;
#ifdef _OPENMP
  if (!omp_in_parallel()) threads = std::min(omp_get_max_threads(), std::max(1, n / 8));
#endif
  std::vector<std::unique_ptr<detail::SimRun>> extra;
  for (int t = 1; t < threads; ++t) {
    extra.push_back(std::make_unique<detail::SimRun>(fz, plan));
    extra.back()->prime_for_analysis();
  }
  const auto jacobian_at = [&](const Eigen::VectorXd& zc, double step) {
    const std::uint64_t sig = signature_at(zc);
    bool smooth = true;
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1)
    for (int j = 0; j < n; ++j) {
      bool still = false;
#pragma omp atomic read
      still = smooth;
      if (!still) continue;  // a kink met: the remaining columns are not needed
      int tid = 0;
#ifdef _OPENMP
      tid = omp_get_thread_num();
#endif
      detail::SimRun& r = tid == 0 ? run : *extra[static_cast<std::size_t>(tid - 1)];
      Eigen::VectorXd zj = zc, f_plus(n), f_minus(n);
      const double h = step * scale[j];
      bool same = true;
      for (int sgn = 1; sgn >= -1 && same; sgn -= 2) {
        zj[j] = zc[j] + sgn * h;
        r.load_loop_state(f.pose, zj.data());
        r.period_map();
        r.save_loop_state(f.pose, (sgn > 0 ? f_plus : f_minus).data());
        same = td_signature(r.first, bounds, guard) == sig;
      }
      if (!same) {
#pragma omp atomic write
        smooth = false;
        continue;
      }
      A.col(j) = (f_plus - f_minus) / (2.0 * h);
    }
    return smooth;
  };
  PoseResult r;
  r.rho = -1.0;
  const auto take = [&] {
    if (!A.allFinite()) {
      r.rho = std::numeric_limits<double>::infinity();
      return;
    }
    const Mode mode = dominant_mode(A, 1.0 / rate_hz, radius_m);
    if (std::abs(mode.z) > r.rho) {
      r.rho = std::abs(mode.z);
      r.mode = mode;
      if (out) out->A = A;
    }
  };
  if (jacobian_at(z0, eps)) {
    take();
    return r;
  }
  // The active set switches at the operating point itself (typically a symmetric pose, where
  // several cables sit on t_min at a degenerate vertex of the distribution): the one-period map
  // is piecewise smooth there. Each piece it meets is linearised about a point inside it,
  // z0 + 10 eps d for a seeded random direction d, with steps of eps / 100, and the verdict is
  // the worst piece's. That is the usual test of a piecewise-linear map, not a proof: switching
  // between stable pieces can still be unstable, and the note says the pose was treated so.
  r.switching = true;
  std::mt19937_64 rng(0x5eed + static_cast<std::uint64_t>(f.t_s * 1e6));
  std::normal_distribution<double> gauss(0.0, 1.0);
  constexpr int kPieces = 4, kTries = 12;
  int pieces = 0;
  for (int t = 0; t < kTries && pieces < kPieces; ++t) {
    Eigen::VectorXd d(n);
    for (int j = 0; j < n; ++j) d[j] = gauss(rng);
    d /= d.cwiseAbs().maxCoeff();
    if (!jacobian_at(z0 + 10.0 * eps * scale.cwiseProduct(d), eps / 100.0)) continue;
    take();
    ++pieces;
  }
  if (pieces == 0)
    untrusted =
        "the tension distribution's active set (or the guard) switches within every "
        "linearisation step tried: the command is not differentiable there";
  return r;
}

std::vector<std::string> loop_notes(const Scenario& sc, const ControllerConfig& cfg) {
  std::vector<std::string> notes;
  const std::unique_ptr<Controller> c = make_controller(*sc.controller_robot, cfg);
  if (c->state_interface() == Controller::StateInterface::Undeclared)
    notes.push_back("controller \"" + cfg.type +
                    "\" does not declare its states (Controller::state_interface): analysed as "
                    "stateless, so states it keeps between calls are left out of the verdict");
  if (const char* a = c->loop_state_assumption()) notes.emplace_back(a);
  return notes;
}

// An upper bound of the one-period map's state size, for the cost estimate before any work.
double loop_states_bound(const Scenario& sc, int delay, bool whole) {
  if (!whole) return kN * (1.0 + delay);
  return loop_state_size_bound(sc, delay);
}

}  // namespace

std::vector<std::string> linearisation_notes(const Scenario& sc) {
  ControllerConfig cfg = sc.controller;
  cfg.gain_scale_auto = false;
  return loop_notes(sc, cfg);
}

double loop_state_size_bound(const Scenario& sc, int delay) {
  const DriveModel drive = resolve_drive_model(*sc.plant_robot, sc.plant);
  const double m = sc.plant_robot->num_cables();
  const double drum = drive.winch ? 2.0 * m : 0.0, stretch = drive.elastic ? m : 0.0;
  const double est =
      sc.sim.estimator == EstimatorKind::ForwardKinematics ? PoseEstimator::kLoopStates : 0.0;
  double ctrl = 0.0;
  try {
    ControllerConfig cfg = sc.controller;  // the law's states do not depend on its gains
    cfg.gain_scale_auto = false;
    cfg.gain_scale = 1.0;
    const std::unique_ptr<Controller> c = make_controller(*sc.controller_robot, cfg);
    if (c->state_interface() == Controller::StateInterface::Exposed) ctrl = c->loop_state_size();
  } catch (const ConfigError&) {
    ctrl = 24.0;  // the largest of the built-in laws (idc_eso); the analysis will say what is wrong
  }
  return kN + drum + stretch + est + delay * (kN + 2.0 * m) + ctrl;
}

namespace {

double end_of_path_s(const Scenario& sc) { return sc.trajectory->duration_s(); }

// log rho for the root searches: rho = 1 is the boundary; an infinite or NaN rho (a non-finite
// map) counts as far unstable, so that a secant through it is not taken.
double log_rho(double rho) {
  if (!(rho > 0.0)) return -50.0;
  if (!std::isfinite(rho)) return std::numeric_limits<double>::infinity();
  return std::log(rho);
}

// Narrows a bracket of the boundary rho = 1 in x (the log of a gain scale or of a rate): x_s
// stable (y_s = log rho < 0), x_u unstable (y_u >= 0), until |x_u - x_s| <= tol. The spectral
// radius is a maximum over modes: on the stable side it is usually another, slow mode's, nearly
// flat, so a secant through both ends is poor. On the unstable side it is the crossing mode's,
// and log rho is close to linear in x there: the estimate is the line through the two unstable
// points nearest the boundary (x_u2, y_u2 the other one; NaN: none yet, then plain bisection).
// Each estimate is followed by a probe tol / 2 across it, towards the other end, so that a good
// estimate closes the bracket at once. A line is drawn again only once a new unstable point is
// found (else it would give the same estimate): in between, and after eight, bisection.
// Estimates are kept inside the middle 96 % of the bracket. `eval(x)` returns log rho at x. Where
// bisection alone takes 7 evaluations from a factor 2 to 1 %, this usually takes 2 or 3
// (tests/test_whole_loop.cpp).
template <class Eval>
void refine_boundary(double& x_s, double& y_s, double& x_u, double& y_u, double x_u2, double y_u2,
                     double tol, Eval&& eval) {
  const auto take = [&](double x, double y) {
    if (y < 0.0) {
      x_s = x;
      y_s = y;
    } else {
      x_u2 = x_u;
      y_u2 = y_u;
      x_u = x;
      y_u = y;
    }
  };
  bool fresh = true;  // the last evaluation added an unstable point: a new line to try
  for (int step = 0; std::abs(x_u - x_s) > tol; ++step) {
    const double w = x_u - x_s;
    double x = 0.5 * (x_s + x_u);
    const bool line = fresh && step < 8 && std::isfinite(y_u) && std::isfinite(y_u2) &&
                      std::isfinite(x_u2) && y_u2 > y_u && x_u2 != x_u;
    if (line) {
      const double root = x_u - y_u * (x_u2 - x_u) / (y_u2 - y_u);
      x = x_s + std::clamp((root - x_s) / w, 0.02, 0.98) * w;
    }
    const double y = eval(x);
    take(x, y);
    fresh = y >= 0.0;
    if (!line || std::abs(x_u - x_s) <= tol) continue;
    // The probe: across the estimate by tol / 2, on the side the boundary lies.
    const double dir = (y < 0.0 ? 1.0 : -1.0) * (w > 0.0 ? 1.0 : -1.0);
    const double xp = x + dir * 0.5 * tol;
    if ((xp - x_s) * (x_u - xp) > 0.0) {
      const double yp = eval(xp);
      take(xp, yp);
      fresh = fresh || yp >= 0.0;
    }
  }
}

int delay_of(const Scenario& sc, const StabilityOptions& opt) {
  return opt.delay_samples >= 0 ? opt.delay_samples : sc.sim.delay_samples;
}

void check_scenario(const Scenario& sc, const StabilityOptions& opt) {
  if (!sc.plant_robot || !sc.controller_robot || !sc.trajectory)
    throw ConfigError("stability: the scenario needs a robot, a controller model and a path");
  if (opt.poses < 1) throw ConfigError("stability: poses: expected >= 1");
  if (!(opt.fd_step > 0.0)) throw ConfigError("stability: fd_step: expected > 0");
  if (!(opt.gain_scale > 0.0) || !std::isfinite(opt.gain_scale))
    throw ConfigError("stability: gain_scale: expected a positive scale");
  if (!(sc.sim.dt_s >= kMinControlPeriod_s))
    throw ConfigError(
        "stability: simulator.dt_s: expected >= " + format_shortest(kMinControlPeriod_s) + " s");
}

SampledAnalysis analyse_with(const Scenario& sc, const ControllerConfig& cfg,
                             const std::vector<FrozenPose>& poses, double rate_hz, int delay,
                             double eps, bool whole) {
  check_rate(rate_hz);
  SampledAnalysis a;
  a.rate_hz = rate_hz;
  a.period_s = 1.0 / rate_hz;
  a.substeps = substeps_for(a.period_s, sc.sim.dt_s);
  Loop loop(sc, cfg);
  const double radius = loop.platform_radius_m();
  a.spectral_radius = -1.0;
  a.states = kN * (1 + delay);
  std::vector<double> switching;  // the path times of the poses whose active set switches
  if (whole) {
    a.notes = loop_notes(sc, cfg);
    a.untrusted = static_limit(sc, cfg, poses);
  }
  // The whole loop's poses are independent (each its own run): shared among threads, then read
  // in pose order exactly as a serial pass would (the first untrusted pose or error ends it).
  // Inside a parallel region (a study's runs) they stay serial, the Jacobians' columns too.
  const long np = static_cast<long>(poses.size());
  std::vector<PoseResult> res(static_cast<std::size_t>(np));
  std::vector<std::string> whys(static_cast<std::size_t>(np));
  std::vector<int> sizes(static_cast<std::size_t>(np), a.states);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(np));
  if (whole && a.untrusted.empty()) {
    bool outer = false;
#ifdef _OPENMP
    outer = np > 1 && !omp_in_parallel() && omp_get_max_threads() > 1;
#endif
#pragma omp parallel for schedule(dynamic, 1) if (outer)
    for (long i = 0; i < np; ++i) {
      const auto k = static_cast<std::size_t>(i);
      try {
        res[k] =
            analyse_pose_whole(sc, cfg, poses[k], rate_hz, delay, eps, radius, whys[k], sizes[k]);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  }
  for (std::size_t i = 0; i < poses.size() && a.untrusted.empty(); ++i) {
    if (errors[i]) std::rethrow_exception(errors[i]);
    std::string why = whys[i];
    a.states = sizes[i];
    const PoseResult r =
        whole ? res[i] : analyse_pose(loop, poses[i], a.period_s, a.substeps, delay, eps, radius);
    char at[48];
    std::snprintf(at, sizeof at, "at t = %.3g s of the path: ", poses[i].t_s);
    if (!why.empty()) {
      a.untrusted = at + why;
      break;
    }
    if (r.switching) switching.push_back(poses[i].t_s);
    if (r.rho > a.spectral_radius) {
      a.spectral_radius = r.rho;
      a.worst_pose = static_cast<int>(i);
      a.worst_t_s = poses[i].t_s;
      a.dominant = r.mode;
    }
  }
  if (!switching.empty() && a.untrusted.empty()) {
    std::string list;
    for (double t : switching) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%s%.3g", list.empty() ? "" : ", ", t);
      list += buf;
    }
    a.notes.push_back("at t = " + list +
                      " s the tension distribution's active set switches at the operating point "
                      "(a degenerate vertex, typical of a symmetric pose): the map is piecewise "
                      "smooth there, and the spectral radius is the worst of the pieces met "
                      "around it (docs/MODEL.md §Whole-loop stability)");
  }
  if (!a.untrusted.empty()) a.spectral_radius = std::numeric_limits<double>::quiet_NaN();
  if (whole && a.untrusted.empty() && !poses.empty()) {
    // The substeps of the run as planned (a winch may shorten the step below dt_s).
    const Scenario fz = frozen_scenario(sc, cfg, poses.front(), rate_hz, delay);
    a.substeps = detail::plan_simulation(fz).steps_per_sample;
  }
  return a;
}

}  // namespace

const char* dof_name(int dof) {
  static const char* names[] = {"x", "y", "z", "theta_x", "theta_y", "theta_z"};
  return dof >= 0 && dof < 6 ? names[dof] : "?";
}

std::vector<FrozenPose> frozen_poses(const Scenario& sc, int count) {
  std::vector<FrozenPose> out;
  const double t_end = end_of_path_s(sc);
  Reference r;
  for (int k = 0; k < count; ++k) {
    const double t = count > 1 ? t_end * k / (count - 1) : 0.0;
    sc.trajectory->evaluate(t, r);
    out.push_back({t, r.pose});
  }
  return out;
}

SampledAnalysis analyse_sampled(const Scenario& sc, double rate_hz, const StabilityOptions& opt) {
  check_scenario(sc, opt);
  return analyse_with(sc, analysed_config(sc, opt), frozen_poses(sc, opt.poses), rate_hz,
                      delay_of(sc, opt), opt.fd_step, opt.whole_loop);
}

double rk4_max_stable_step(std::complex<double> lambda) {
  const double mag = std::abs(lambda);
  if (mag < 1e-300) return std::numeric_limits<double>::infinity();
  if (lambda.real() > 0.0) return 0.0;
  const std::complex<double> dir = lambda / mag;
  auto amp = [&](double r) {
    const std::complex<double> z = r * dir;
    return std::abs(1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0))));
  };
  // |R| first exceeds 1 before |z| = 3 on every ray of the left half-plane (the region's
  // farthest point, on the real axis, is 2.785). Scan, then bisect the first crossing.
  const int n = 3000;
  double lo = 0.0, hi = -1.0;
  for (int i = 1; i <= n; ++i) {
    const double r = 3.0 * i / n;
    if (amp(r) > 1.0 + 1e-12) {
      hi = r;
      break;
    }
    lo = r;
  }
  if (hi < 0) return 3.0 / mag;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (amp(mid) > 1.0 + 1e-12 ? hi : lo) = mid;
  }
  return lo / mag;
}

ContinuousAnalysis analyse_continuous(const Scenario& sc, const StabilityOptions& opt) {
  check_scenario(sc, opt);
  Loop loop(sc, analysed_config(sc, opt));
  ContinuousAnalysis out;
  out.max_real_part = -std::numeric_limits<double>::infinity();
  out.rk4_max_step_s = std::numeric_limits<double>::infinity();
  const std::vector<FrozenPose> poses = frozen_poses(sc, opt.poses);
  const double eps = opt.fd_step;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    loop.freeze(poses[i]);
    Eigen::Matrix<double, kN, kN> A;
    double d[kN] = {0};
    double fp[kN], fm[kN];
    for (int j = 0; j < kN; ++j) {
      d[j] = eps;
      loop.continuous_rate(loop.state_of(d), fp);
      d[j] = -eps;
      loop.continuous_rate(loop.state_of(d), fm);
      d[j] = 0.0;
      for (int r = 0; r < kN; ++r) A(r, j) = (fp[r] - fm[r]) / (2.0 * eps);
    }
    Eigen::EigenSolver<Eigen::Matrix<double, kN, kN>> es(A, false);
    double worst_re = -std::numeric_limits<double>::infinity(), h = out.rk4_max_step_s;
    for (int r = 0; r < kN; ++r) {
      worst_re = std::max(worst_re, es.eigenvalues()[r].real());
      h = std::min(h, rk4_max_stable_step(es.eigenvalues()[r]));
    }
    out.max_real_part = std::max(out.max_real_part, worst_re);
    if (h < out.rk4_max_step_s || out.eigenvalues.empty()) {
      out.rk4_max_step_s = h;
      out.worst_pose = static_cast<int>(i);
      out.eigenvalues.assign(es.eigenvalues().data(), es.eigenvalues().data() + kN);
    }
  }
  return out;
}

RateBoundary min_stable_rate(const Scenario& sc, const StabilityOptions& opt) {
  check_scenario(sc, opt);
  if (!(opt.rate_min_hz > 0.0) || !(opt.rate_max_hz > opt.rate_min_hz))
    throw ConfigError("stability: expected 0 < rate_min_hz < rate_max_hz");
  if (!(opt.rel_tol > 0.0)) throw ConfigError("stability: rel_tol: expected > 0");
  const ControllerConfig cfg = analysed_config(sc, opt);
  const std::vector<FrozenPose> poses = frozen_poses(sc, opt.poses);
  const int delay = delay_of(sc, opt);
  RateBoundary b;
  auto at = [&](double rate) {
    ++b.evaluations;
    return analyse_with(sc, cfg, poses, rate, delay, opt.fd_step, opt.whole_loop);
  };
  SampledAnalysis hi = at(opt.rate_max_hz);
  if (!hi.untrusted.empty()) {
    b.untrusted = hi.untrusted;
    b.below = hi;
    return b;
  }
  if (!(hi.spectral_radius < 1.0)) {
    b.stable_at_max = false;
    b.below = hi;
    return b;
  }
  // Scan down 8 rates per decade to the first unstable rate.
  const double factor = std::pow(10.0, 1.0 / 8.0);
  SampledAnalysis lo;
  bool bracketed = false;
  for (double r = opt.rate_max_hz / factor; r >= opt.rate_min_hz * (1 - 1e-12); r /= factor) {
    SampledAnalysis a = at(r);
    if (!a.untrusted.empty()) {
      b.untrusted = a.untrusted;
      b.above = hi;
      return b;
    }
    if (!(a.spectral_radius < 1.0)) {
      lo = a;
      bracketed = true;
      break;
    }
    hi = a;
  }
  b.above = hi;
  b.min_stable_rate_hz = hi.rate_hz;
  if (!bracketed) return b;  // stable down to the bracket's bottom
  // hi (stable) and lo (unstable) narrowed on x = log rate, the analyses kept with their ends.
  double x_s = std::log(hi.rate_hz), y_s = log_rho(hi.spectral_radius);
  double x_u = std::log(lo.rate_hz), y_u = log_rho(lo.spectral_radius);
  bool untrusted = false;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  refine_boundary(x_s, y_s, x_u, y_u, nan, nan, std::log1p(opt.rel_tol), [&](double x) {
    if (untrusted) return -1.0;  // stops the search: the bracket is abandoned below
    SampledAnalysis mid = at(std::exp(x));
    if (!mid.untrusted.empty()) {
      b.untrusted = mid.untrusted;
      untrusted = true;
      x_s = x_u = x;
      return -1.0;
    }
    const double y = log_rho(mid.spectral_radius);
    (y < 0.0 ? hi : lo) = mid;
    return y;
  });
  if (untrusted) return b;
  b.found = true;
  b.above = hi;
  b.below = lo;
  b.min_stable_rate_hz = hi.rate_hz;
  return b;
}

LoopLinearisation linearise_loop(const Scenario& sc, double rate_hz, const FrozenPose& pose,
                                 const StabilityOptions& opt) {
  check_scenario(sc, opt);
  check_rate(rate_hz);
  const ControllerConfig cfg = analysed_config(sc, opt);
  LoopLinearisation out;
  out.untrusted = static_limit(sc, cfg, {pose});
  if (!out.untrusted.empty()) return out;
  Loop loop(sc, cfg);
  int states = 0;
  const PoseResult r = analyse_pose_whole(sc, cfg, pose, rate_hz, delay_of(sc, opt), opt.fd_step,
                                          loop.platform_radius_m(), out.untrusted, states, &out);
  out.spectral_radius = out.untrusted.empty() ? r.rho : std::numeric_limits<double>::quiet_NaN();
  out.switching = r.switching;
  return out;
}

std::vector<Eigen::VectorXd> loop_periods(const Scenario& sc, double rate_hz,
                                          const FrozenPose& pose, const Eigen::VectorXd& z,
                                          int periods, const StabilityOptions& opt) {
  check_scenario(sc, opt);
  check_rate(rate_hz);
  Scenario fz = frozen_scenario(sc, analysed_config(sc, opt), pose, rate_hz, delay_of(sc, opt));
  fz.sim.t_end_s = (periods + 3.0) / rate_hz;
  const detail::SimPlan plan = detail::plan_simulation(fz);
  detail::SimRun run(fz, plan);
  run.prime_for_analysis();
  if (z.size() != run.loop_state_size())
    throw ConfigError("loop_periods: z: expected " + std::to_string(run.loop_state_size()) +
                      " numbers (the loop state of linearise_loop), got " +
                      std::to_string(z.size()));
  run.load_loop_state(pose.pose, z.data());
  std::vector<Eigen::VectorXd> out;
  // The simulator's own steps (Simulator::step: iterate() over one period, with its metrics
  // and divergence checks), not the analysis' period_map().
  for (int p = 0; p < periods; ++p) {
    bool go = true;
    for (int i = 0; i < plan.steps_per_sample && go; ++i) go = run.iterate();
    if (!go && run.status == StepStatus::Diverged) break;
    Eigen::VectorXd zk(z.size());
    run.save_loop_state(pose.pose, zk.data());
    out.push_back(zk);
  }
  return out;
}

GainBoundary boundary_gain_scale(const Scenario& sc, double rate_hz, double s_max,
                                 const StabilityOptions& opt) {
  check_scenario(sc, opt);
  check_rate(rate_hz);
  ControllerConfig base = sc.controller;
  base.gain_scale_auto = false;
  base.gain_scale *= opt.gain_scale;
  const std::vector<FrozenPose> poses = frozen_poses(sc, opt.poses);
  const int delay = delay_of(sc, opt);
  GainBoundary g;
  // log rho at scale s (rho < 1: stable).
  auto rho_at = [&](double s) {
    ControllerConfig c = base;
    c.gain_scale *= s;
    ++g.evaluations;
    const SampledAnalysis a =
        analyse_with(sc, c, poses, rate_hz, delay, opt.fd_step, opt.whole_loop);
    if (!a.untrusted.empty())
      throw ConfigError(
          "controller: gain_scale \"auto\": the loop's linearisation cannot be trusted, " +
          a.untrusted + " (give a numeric gain_scale)");
    return log_rho(a.spectral_radius);
  };
  // Stable at s_lo, unstable at s_hi: down from s_max by at least a factor 2 a step, further
  // (up to 16) where the line through the last two unstable points puts the boundary beyond
  // (overshooting it by a fifth, so that the step usually brackets it), then refine_boundary.
  double s_hi = s_max, y_hi = rho_at(s_hi);
  if (y_hi < 0.0) {
    g.stable_at_max = true;
    g.stable_scale = s_max;
    return g;
  }
  double s_lo = s_hi, y_lo = y_hi, s_prev = 0.0, y_prev = 0.0;
  for (int i = 0;; ++i) {
    double factor = 2.0;
    if (i > 0 && std::isfinite(y_hi) && std::isfinite(y_prev) && y_prev > y_hi) {
      // x = log s; the line through (log s_prev, y_prev) and (log s_hi, y_hi) crosses 0 at
      // log s_hi - y_hi / slope.
      const double slope = (y_prev - y_hi) / std::log(s_prev / s_hi);
      factor = std::clamp(std::exp(1.2 * y_hi / slope), 2.0, 16.0);
    }
    s_lo = s_hi / factor;
    if (!(s_lo > s_max * std::ldexp(1.0, -40))) {
      g.unstable_scale = s_hi;
      return g;
    }
    y_lo = rho_at(s_lo);
    if (y_lo < 0.0) break;
    s_prev = s_hi;
    y_prev = y_hi;
    s_hi = s_lo;
    y_hi = y_lo;
  }
  double x_s = std::log(s_lo), y_s = y_lo, x_u = std::log(s_hi), y_u = y_hi;
  const double x_u2 = s_prev > 0.0 ? std::log(s_prev) : std::numeric_limits<double>::quiet_NaN();
  refine_boundary(x_s, y_s, x_u, y_u, x_u2, y_prev, std::log1p(opt.rel_tol),
                  [&](double x) { return rho_at(std::exp(x)); });
  s_lo = std::exp(x_s);
  s_hi = std::exp(x_u);
  g.found = true;
  g.stable_scale = s_lo;
  g.unstable_scale = s_hi;
  return g;
}

double auto_gain_scale(const Scenario& sc, double rate_hz, double margin,
                       const StabilityOptions& opt) {
  check_scenario(sc, opt);
  check_rate(rate_hz);
  if (!(margin >= 1.0) || !std::isfinite(margin))
    throw ConfigError("controller: gain_margin: expected a number >= 1, got " +
                      format_shortest(margin));
  ControllerConfig base = sc.controller;
  base.gain_scale_auto = false;
  base.gain_scale *= opt.gain_scale;
  {
    // A law's own discrete parts (an observer) do not scale with the gains: one unstable at
    // this period is named, not searched for down to a vanishing gain scale.
    std::string why;
    if (!make_controller(*sc.controller_robot, base)->check_period(1.0 / rate_hz, &why))
      throw ConfigError("controller: " + why);
  }
  const std::vector<FrozenPose> poses = frozen_poses(sc, opt.poses);
  const int delay = delay_of(sc, opt);
  // The search's cost grows as 1/rate (the period map integrates one period in steps of dt_s):
  // its worst case is refused up front (docs/INPUT_LIMITS.md) rather than run for minutes.
  // At most 41 steps down (a factor 2 or more each), 4 line estimates with their probes, then
  // bisection from a factor of at most 16.
  const double evals = 41.0 + 8.0 + std::ceil(std::log2(std::log(16.0) / std::log1p(opt.rel_tol)));
  const double cost = evals * static_cast<double>(poses.size()) * 2.0 *
                      loop_states_bound(sc, delay, opt.whole_loop) *
                      substeps_for(1.0 / rate_hz, sc.sim.dt_s);
  if (!(cost <= kMaxAutoGainSteps))
    throw ConfigError("controller: gain_scale \"auto\": the search at control.rate_hz " +
                      format_shortest(rate_hz) + " Hz with dt_s " + format_shortest(sc.sim.dt_s) +
                      " s may take " + format_shortest(cost) + " RK4 steps, more than " +
                      format_shortest(kMaxAutoGainSteps) +
                      " (raise rate_hz or dt_s, or give a numeric gain_scale)");
  // s*: scales above `margin` are not searched, the rule never raises the gains above the
  // scenario's.
  const GainBoundary g = boundary_gain_scale(sc, rate_hz, margin, opt);
  if (g.stable_at_max) return 1.0;
  if (!g.found)
    throw ConfigError("controller: gain_scale \"auto\": the loop at " + format_shortest(rate_hz) +
                      " Hz is unstable down to a scale of " + format_shortest(g.unstable_scale));
  return std::min(1.0, g.stable_scale / margin);
}

}  // namespace cdpr
