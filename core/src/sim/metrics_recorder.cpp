#include "metrics_recorder.hpp"

#include <cmath>

#include "cdpr/model/so3.hpp"

namespace cdpr::detail {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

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

MetricsRecorder::MetricsRecorder(const Scenario& sc, const SimPlan& plan, bool own_plant,
                                 SimResult& r)
    : truth_(*sc.plant_robot),
      o_(sc.sim),
      plan_(plan),
      tmin_limit_(sc.controller_robot->t_min_N()),
      own_plant_(own_plant),
      slack_(sc.plant.slack_cables),
      r_(r),
      kin_true_(truth_),
      kin_interference_(truth_),
      interference_options_(hull_interference_options(truth_, o_.interference_cable_radius_m)) {
  Metrics& M = r_.metrics;
  M.min_tension_N = INFINITY;
  M.max_tension_N = -INFINITY;
  if (plan_.log_every > 0)
    r_.log.reserve(static_cast<std::size_t>(plan_.n_steps / plan_.log_every + 2));
}

void MetricsRecorder::check_interference(const PlantState& s) {
  SimResult::Interference& I = r_.interference;
  inverse_kinematics(truth_, s.pose(), kin_interference_);
  const InterferenceResult ir =
      cdpr::check_interference(truth_, s.pose(), kin_interference_, interference_options_);
  ++I.checked;
  I.samples += ir.any();
  I.cable_cable_samples += ir.cable_cable > 0;
  I.cable_platform_samples += ir.cable_platform > 0;
  if (!(I.min_cable_distance_m <= ir.min_distance_m))  // NaN at the start
    I.min_cable_distance_m = ir.min_distance_m;
}

void MetricsRecorder::log_row(double t, const PlantState& s, const Reference& ref, const Vec6& e,
                              const ControlOutput& out, const VecM& tension_at_start,
                              KinematicsData& kin_log) {
  LogRow row;
  row.t_s = t;
  row.desired = ref.pose;
  row.actual = s.pose();
  row.error = e;
  inverse_kinematics(truth_, row.actual, kin_log);
  row.L_m = kin_log.L;
  row.tensions_N = out.tensions_N;
  // The plant's clipping of the logged command; identification needs what acted.
  row.applied_tensions_N = own_plant_ ? tension_at_start
                           : slack_   ? VecM(out.tensions_N.cwiseMax(0.0))
                                      : out.tensions_N;
  row.tension_clipped = (row.applied_tensions_N.array() != out.tensions_N.array()).any();
  row.flags = out.flags;
  r_.log.push_back(row);
}

Vec6 MetricsRecorder::record(long k, double t, const StateVec& x, const Reference& ref,
                             const ControlOutput& out, const VecM& tension_at_start,
                             KinematicsData& kin_log) {
  const PlantState s = unpack(x);
  if (o_.check_interference) check_interference(s);
  const long n_steps = plan_.n_steps;
  const double h = plan_.h_s;
  Metrics& M = r_.metrics;
  const Vec6 e = pose_error(ref.pose, s.pose());
  // Trapezoid weights for the RMS integral over [0, t_end].
  const double wgt = (k == 0 || k == n_steps) ? 0.5 * h : h;
  Vec6 e_rep = e;
  e_rep.tail<3>() *= kRadToDeg;
  sum_sq_ += wgt * e_rep.cwiseAbs2();
  const double ep = e.head<3>().norm(), er = e.tail<3>().norm() * kRadToDeg;
  sum_p2_ += wgt * ep * ep;
  sum_r2_ += wgt * er * er;
  weight_total_ += wgt;
  M.max = M.max.cwiseMax(e_rep.cwiseAbs());
  M.max_position_m = std::max(M.max_position_m, ep);
  M.max_rotation_deg = std::max(M.max_rotation_deg, er);
  const double tmin_cmd = out.tensions_N.minCoeff();
  M.min_tension_N = std::min(M.min_tension_N, tmin_cmd);
  M.max_tension_N = std::max(M.max_tension_N, out.tensions_N.maxCoeff());
  bool below = false;  // some cable below its own t_min
  for (int i = 0; i < out.tensions_N.size(); ++i)
    below |= out.tensions_N[i] < tmin_limit_[i] - kTensionTolerance_N;
  if (k < n_steps && below) M.time_below_min_s += h;
  if (k < n_steps && (out.flags & kTdInfeasible)) {
    if (M.td_infeasible_steps++ == 0) M.td_first_infeasible_s = t;
  }
  if (k % plan_.force_every == 0 || k == n_steps) {
    const double f_int = internal_force_N(truth_, s.pose(), out, kin_true_);
    sum_f2_ += f_int * f_int;
    ++force_samples_;
    M.max_internal_force_N = std::max(M.max_internal_force_N, f_int);
  }
  if (plan_.log_every > 0 && (k % plan_.log_every == 0 || k == n_steps))
    log_row(t, s, ref, e, out, tension_at_start, kin_log);
  return e;
}

void MetricsRecorder::finish(long steps) {
  Metrics& M = r_.metrics;
  M.simulated_s = static_cast<double>(steps) * plan_.h_s;
  if (weight_total_ > 0) {
    M.rms = (sum_sq_ / weight_total_).cwiseSqrt();
    M.rms_position_m = std::sqrt(sum_p2_ / weight_total_);
    M.rms_rotation_deg = std::sqrt(sum_r2_ / weight_total_);
  }
  if (force_samples_ > 0)
    M.rms_internal_force_N = std::sqrt(sum_f2_ / static_cast<double>(force_samples_));
}

}  // namespace cdpr::detail
