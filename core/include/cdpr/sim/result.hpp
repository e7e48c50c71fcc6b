// What a simulation returns: status, metrics (paper Figs. 5 and 7) and the decimated log.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "cdpr/model/types.hpp"

namespace cdpr {

/// Per docs/MODEL.md §Metrics: per DOF [x, y, z (m), theta_x, theta_y, theta_z (deg)].
struct Metrics {
  Vec6 rms = Vec6::Zero();                            ///< sqrt((1/T) int e^2 dt)
  Vec6 max = Vec6::Zero();                            ///< max |e|
  double rms_position_m = 0, max_position_m = 0;      ///< Euclidean norm of the position error
  double rms_rotation_deg = 0, max_rotation_deg = 0;  ///< norm of the rotation-vector error
  double min_tension_N = 0, max_tension_N = 0;        ///< commanded, over every step
  double time_below_min_s = 0;                        ///< time with some command below t_min
  long td_infeasible_steps = 0;                       ///< steps whose wrench request was infeasible
  double td_first_infeasible_s = -1.0;  ///< the first of those steps' time; -1 when none
  /// "rate_limited" distribution: the calls whose tension_rate_limit_N no distribution could
  /// meet (answered without the limit); -1 with any other method.
  long td_rate_limit_dropped = -1;
  double simulated_s = 0;  ///< time actually simulated
  /// |P (t_cmd - t_TD)|, P the projector on null(W) of the true robot at the actual pose: the
  /// internal force the command adds beyond the distribution's, sampled at 2 kHz
  /// (docs/MODEL.md §Metrics).
  double max_internal_force_N = 0, rms_internal_force_N = 0;
};

enum class RunStatus { Ok, Diverged };
const char* to_string(RunStatus s);

/// Why a run was stopped (None while it runs or when it finished).
enum class DivergenceReason {
  None,
  NonFiniteState,
  PositionBound,
  RotationBound,
  NoCableEquilibrium
};
/// "non-finite state", "position error above bound", "rotation error above bound", "no
/// catenary equilibrium" (a sagging cable with no solution, e.g. too short for its span), "".
const char* to_string(DivergenceReason r);

/// The stability class of a run (docs/MODEL.md §Stability):
///   diverged     the state left the divergence bounds or became non-finite;
///   limit_cycle  bounded, but over the tail (the last quarter of the run) some commanded
///                tension is below 0 N (a cable the plant lets go slack, or pushes), or the
///                error is dominated by a high-frequency oscillation;
///   stable       neither.
enum class StabilityClass { Stable, LimitCycle, Diverged };
/// "stable", "limit_cycle", "diverged".
const char* to_string(StabilityClass c);

/// The class and the tail statistics it was decided on.
struct StabilityVerdict {
  StabilityClass cls = StabilityClass::Stable;
  std::string reason;               ///< why limit_cycle or diverged; empty when stable
  double tail_start_s = 0.0;        ///< the tail is [tail_start_s, end]
  double tail_min_tension_N = 0.0;  ///< lowest command in the tail
  long tail_negative_samples = 0;   ///< samples in the tail with a command below 0 N
  /// RMS of the second difference of the pose error between control samples over the RMS of
  /// the error, position and rotation: (2 pi f T)^2 for a smooth error at frequency f, 4 for
  /// an oscillation at the Nyquist frequency. Above kOscillationRatio: an oscillation.
  double oscillation_position = 0.0, oscillation_rotation = 0.0;
  double tail_rms_position_m = 0.0, tail_rms_rotation_rad = 0.0;
};
/// The share of high-frequency content that makes a bounded run a limit cycle: an oscillation
/// at the Nyquist frequency of at least a fortieth of the error (and, at a tenth of the
/// Nyquist frequency, about a quarter of it).
inline constexpr double kOscillationRatio = 0.1;
/// The tail over which the class is decided: the last quarter of the simulated time.
inline constexpr double kStabilityTailFraction = 0.25;

struct LogRow {
  double t_s;
  Pose desired, actual;
  Vec6 error;  ///< pose error (m, rad)
  VecM L_m;
  VecM tensions_N;          ///< commanded by the controller
  VecM applied_tensions_N;  ///< what the plant applied (slack cables: negative commands act as 0)
  bool tension_clipped;     ///< applied differs from commanded (some cable slack)
  unsigned flags;
};

/// The pose estimator's cost and error (docs/MODEL.md §State estimation), over its forward
/// kinematics calls: one per control sample, one per RK4 stage in continuous control. Empty
/// (calls = 0) with true-pose feedback.
struct EstimatorStats {
  long calls = 0;
  long failed = 0;        ///< NoConvergence or InvalidInput: the previous estimate was held
  long inconsistent = 0;  ///< least-squares poses above the residual tolerance (used)
  double mean_fk_us = 0, max_fk_us = 0;  ///< wall time of one forward_kinematics_lm call
  double mean_iterations = 0;
  double rms_position_m = 0, max_position_m = 0;      ///< |p_hat - p|, the true p
  double rms_rotation_deg = 0, max_rotation_deg = 0;  ///< |log(R_hat R^T)|
};

struct SimResult {
  RunStatus status = RunStatus::Ok;
  double t_diverged_s = -1.0;
  DivergenceReason diverged_reason = DivergenceReason::None;
  Metrics metrics;
  std::vector<LogRow> log;
  long steps = 0;
  double wall_s = 0.0;
  StabilityVerdict stability;
  double plant_step_s = 0.0;    ///< h: dt_s, or T/k with k = ceil(T/dt_s) when sampled
  int substeps_per_sample = 1;  ///< k (1 in continuous control)
  double gain_scale = 1.0;      ///< the scale the controller's gains were built with
  /// With SimOptions::linear_analysis and sampled control: the linearised spectral radius of
  /// the one-period map at this rate (worst over the frozen poses); NaN otherwise.
  double spectral_radius = std::numeric_limits<double>::quiet_NaN();
  /// Why that spectral radius is not given (the linearisation cannot be trusted), or empty.
  std::string linear_analysis_untrusted;
  /// What the linear analysis behind spectral_radius or gain_scale "auto" assumed (a controller
  /// analysed as stateless, frozen adaptive parameters, piecewise-smooth poses).
  std::vector<std::string> linear_analysis_notes;
  /// With SimOptions::check_interference: the steps checked, those with any interference, and
  /// the smallest distance between two cables' centre lines over the run (m; NaN when off).
  struct Interference {
    long checked = 0;
    long samples = 0;
    long cable_cable_samples = 0;
    long cable_platform_samples = 0;
    double min_cable_distance_m = std::numeric_limits<double>::quiet_NaN();
  } interference;
  EstimatorStats estimator;

  /// One line in the style of Ceres' Summary::BriefReport(): status, why, when, main errors.
  std::string report() const;
};

}  // namespace cdpr
