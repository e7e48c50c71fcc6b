#include "cdpr/sim/estimator.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "cdpr/model/so3.hpp"

namespace cdpr {

namespace {
constexpr double kRadToDeg = 180.0 / M_PI;
}  // namespace

LowPassDifferentiator::LowPassDifferentiator(double bandwidth_hz, double damping, double period_s)
    : period_s_(period_s) {
  // H(z) = w^2 K (z^2 - 1) / (a0 z^2 + a1 z + a2), K = 2 / T: the bilinear map of H(s) with
  // numerator and denominator multiplied by (z + 1)^2.
  const double w = 2.0 * M_PI * bandwidth_hz, K = 2.0 / period_s;
  const double a0 = K * K + 2.0 * damping * w * K + w * w;
  b_ = w * w * K / a0;
  a1_ = 2.0 * (w * w - K * K) / a0;
  a2_ = (K * K - 2.0 * damping * w * K + w * w) / a0;
}

void LowPassDifferentiator::reset(const Vec6& rate) {
  // A ramp of slope `rate` forever: increments rate T, output rate (b 2T = 1 + a1 + a2).
  du1_ = rate * period_s_;
  y1_ = rate;
  y2_ = rate;
}

const Vec6& LowPassDifferentiator::update(const Vec6& du) {
  // y_k = b (u_k - u_{k-2}) - a1 y_{k-1} - a2 y_{k-2}, with u_k - u_{k-2} = du_k + du_{k-1}.
  const Vec6 y = b_ * (du + du1_) - a1_ * y1_ - a2_ * y2_;
  du1_ = du;
  y2_ = y1_;
  y1_ = y;
  return y1_;
}

void LowPassDifferentiator::save_state(double* out) const {
  Vec6::Map(out) = du1_;
  Vec6::Map(out + 6) = y1_;
  Vec6::Map(out + 12) = y2_;
}

void LowPassDifferentiator::load_state(const double* in) {
  du1_ = Eigen::Map<const Vec6>(in);
  y1_ = Eigen::Map<const Vec6>(in + 6);
  y2_ = Eigen::Map<const Vec6>(in + 12);
}

PoseEstimator::PoseEstimator(const RobotModel& model, const SimOptions& options)
    : model_(&model),
      filter_(options.velocity_bandwidth_hz, options.velocity_damping, 1.0 / options.rate_hz),
      kin_(model) {
  // Noisy or quantised lengths fit no pose exactly: a residual within 3 sigma of the length
  // error (noise and the quantiser's q / sqrt(12)) still counts as consistent, so that the
  // Inconsistent count means a model error or an outlier rather than the noise itself.
  const double q = options.encoder_resolution_m;
  const double length_error_m =
      std::sqrt(options.noise_length_m * options.noise_length_m + q * q / 12.0);
  fk_.residual_tolerance_m += 3.0 * length_error_m;
  // At the non-zero minimum of noisy lengths the last steps are below the cost's rounding, and
  // the solver spends its iterations on steps rejected by rounding. A step of 1e-6 of the
  // length error (~1e-6 of the estimate's own error) ends the solve instead; exact lengths keep
  // FkOptions' 1e-14 and their quadratic convergence to ~1e-14 m.
  fk_.parameter_tolerance = std::max(fk_.parameter_tolerance, 1e-6 * length_error_m);
}

void PoseEstimator::reset(const Reference& ref0) {
  estimate_ = ref0.pose;
  filter_.reset(ref0.twist);
  first_ = true;
  calls_ = failed_ = inconsistent_ = 0;
  sum_us_ = max_us_ = sum_iterations_ = 0;
  sum_p2_ = max_p_ = sum_r2_ = max_r_ = 0;
}

const Pose& PoseEstimator::solve(const VecM& lengths_m, const Pose& truth) {
  const FkResult r = forward_kinematics_lm(*model_, lengths_m, estimate_, fk_);
  ++calls_;
  sum_us_ += r.time_us;
  max_us_ = std::max(max_us_, r.time_us);
  sum_iterations_ += r.iterations;
  if (r.status == FkStatus::Converged || r.status == FkStatus::Inconsistent) {
    estimate_ = r.pose;
    inconsistent_ += r.status == FkStatus::Inconsistent;
  } else {
    ++failed_;  // the previous estimate stands
  }
  const Vec6 e = pose_error(truth, estimate_);
  const double ep = e.head<3>().norm(), er = e.tail<3>().norm() * kRadToDeg;
  sum_p2_ += ep * ep;
  sum_r2_ += er * er;
  max_p_ = std::max(max_p_, ep);
  max_r_ = std::max(max_r_, er);
  return estimate_;
}

void PoseEstimator::sample(Measurement& y, const Pose& truth) { sample(y, y.L, truth); }

void PoseEstimator::sample(Measurement& y, const VecM& lengths_m, const Pose& truth) {
  const Pose previous = estimate_;
  const Pose& x = solve(lengths_m, truth);
  y.pose = x;
  // The first sample keeps the filter at the reference twist: the step from the reference pose
  // to the first estimate (an initial offset, a model bias) is no motion.
  if (first_) {
    first_ = false;
    y.twist = filter_.output();
    return;
  }
  Vec6 du;
  du.head<3>() = x.p_world - previous.p_world;
  du.tail<3>() = log_so3(x.R_world_platform * previous.R_world_platform.transpose());
  y.twist = filter_.update(du);
}

void PoseEstimator::evaluate(Measurement& y, const Pose& truth) {
  first_ = false;
  y.pose = solve(y.L, truth);
  inverse_kinematics(*model_, y.pose, kin_);
  // The least-squares twist: (J^T J) xdot = J^T Ldot, J of full rank inside the workspace.
  const Mat6 JtJ = kin_.J.transpose().lazyProduct(kin_.J);
  const Vec6 rhs = kin_.J.transpose() * y.Ldot;
  y.twist = JtJ.ldlt().solve(rhs);
  y.kinematics = &kin_;
  y.kinematics_model = model_;
}

void PoseEstimator::save_loop_state(const Pose& about, double* out) const {
  Vec3::Map(out) = estimate_.p_world - about.p_world;
  Vec3::Map(out + 3) = log_so3(estimate_.R_world_platform * about.R_world_platform.transpose());
  filter_.save_state(out + 6);
}

void PoseEstimator::load_loop_state(const Pose& about, const double* in) {
  estimate_.p_world = about.p_world + Eigen::Map<const Vec3>(in);
  estimate_.R_world_platform = exp_so3(Eigen::Map<const Vec3>(in + 3)) * about.R_world_platform;
  filter_.load_state(in + 6);
  first_ = false;
}

EstimatorStats PoseEstimator::stats() const {
  EstimatorStats s;
  s.calls = calls_;
  s.failed = failed_;
  s.inconsistent = inconsistent_;
  if (calls_ == 0) return s;
  const double n = static_cast<double>(calls_);
  s.mean_fk_us = sum_us_ / n;
  s.max_fk_us = max_us_;
  s.mean_iterations = sum_iterations_ / n;
  s.rms_position_m = std::sqrt(sum_p2_ / n);
  s.max_position_m = max_p_;
  s.rms_rotation_deg = std::sqrt(sum_r2_ / n);
  s.max_rotation_deg = max_r_;
  return s;
}

}  // namespace cdpr
