// State estimation in the loop (docs/MODEL.md §State estimation): the platform pose from the
// encoder lengths by forward kinematics on the controller's model, as a real robot without a
// pose sensor has it, and the twist from that pose. Fixed-size state only: no heap allocation
// per sample.
#pragma once

#include "cdpr/control/controller.hpp"
#include "cdpr/kinematics/forward_kinematics.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/sim/options.hpp"
#include "cdpr/sim/result.hpp"
#include "cdpr/trajectory/trajectory.hpp"

namespace cdpr {

/// Six channels of the low-pass differentiator H(s) = w^2 s / (s^2 + 2 zeta w s + w^2),
/// discretised by Tustin's rule s = (2/T) (z - 1) / (z + 1) at the sample period T, without
/// prewarping: exact on a ramp (a constant rate is read without bias), equal to H to second
/// order at low frequency (the group delay 2 zeta / w), and stable for every w, zeta > 0. The
/// response at a frequency f is H(j (2/T) tan(pi f T)). The input is the increment of the
/// signal since the last sample, so that a rotation enters as the world-frame rotation vector
/// log(R_k R_{k-1}^T) without an accumulated angle.
class LowPassDifferentiator {
 public:
  LowPassDifferentiator(double bandwidth_hz, double damping, double period_s);
  /// The steady state of a signal moving at a constant `rate`: the output is `rate` until the
  /// input says otherwise.
  void reset(const Vec6& rate);
  /// One sample: du = u_k - u_{k-1}; returns the rate estimate y_k.
  const Vec6& update(const Vec6& du);
  const Vec6& output() const { return y1_; }
  /// The whole-loop stability analysis' view of the state: du_{k-1}, y_{k-1}, y_{k-2} (18).
  static constexpr int kStates = 18;
  void save_state(double* out) const;
  void load_state(const double* in);

 private:
  double b_ = 0, a1_ = 0, a2_ = 0;  // normalised by the leading denominator coefficient
  double period_s_;
  Vec6 du1_ = Vec6::Zero(), y1_ = Vec6::Zero(), y2_ = Vec6::Zero();
};

/// The estimator of SimOptions::estimator == ForwardKinematics. The pose is
/// forward_kinematics_lm of the measured lengths on `model` (the controller's: a model error
/// biases the estimate), warm-started from the previous estimate, the first from the reference
/// at t = 0. A least-squares pose whose residual is above tolerance (noisy lengths are never
/// exactly consistent) is used; a failed solve holds the previous estimate.
class PoseEstimator {
 public:
  PoseEstimator(const RobotModel& model, const SimOptions& options);
  /// The warm start of the first solve and the differentiator's state: the reference at t = 0.
  void reset(const Reference& ref0);
  /// Sampled control: y.pose from y.L, y.twist from the differentiator. `truth` (the plant's
  /// pose) only feeds the error statistics.
  void sample(Measurement& y, const Pose& truth);
  /// The same with the pose solved from `lengths_m` instead of y.L (elastic cables: the encoder
  /// lengths with the stretch compensated, l (1 + t/EA)); y.L is left as measured.
  void sample(Measurement& y, const VecM& lengths_m, const Pose& truth);
  /// Continuous control (every RK4 stage): y.pose from y.L and the least-squares twist
  /// y.twist = J(x_hat)^+ y.Ldot, no filter state; y.kinematics is set to the model's
  /// kinematics at the estimate.
  void evaluate(Measurement& y, const Pose& truth);
  const Pose& estimate() const { return estimate_; }
  const FkOptions& fk_options() const { return fk_; }
  /// The statistics of every solve since reset().
  EstimatorStats stats() const;
  /// Sampled control, for the whole-loop stability analysis (docs/MODEL.md §Whole-loop
  /// stability): the states a sample carries to the next, the last estimate as a pose error
  /// about `about` (dp, log(R R_about^T): it is both the solve's warm start and the pose the
  /// next increment is taken from) and the differentiator's 18 (24 in all). load marks the
  /// estimator as past its first sample.
  static constexpr int kLoopStates = 6 + LowPassDifferentiator::kStates;
  void save_loop_state(const Pose& about, double* out) const;
  void load_loop_state(const Pose& about, const double* in);

 private:
  // The FK solve from the previous estimate; returns the new estimate (or the held one).
  const Pose& solve(const VecM& lengths_m, const Pose& truth);

  const RobotModel* model_;
  FkOptions fk_;
  LowPassDifferentiator filter_;
  Pose estimate_;
  bool first_ = true;
  KinematicsData kin_;  // the model's kinematics at the estimate (continuous control)
  long calls_ = 0, failed_ = 0, inconsistent_ = 0;
  double sum_us_ = 0, max_us_ = 0, sum_iterations_ = 0;
  double sum_p2_ = 0, max_p_ = 0, sum_r2_ = 0, max_r_ = 0;
};

}  // namespace cdpr
