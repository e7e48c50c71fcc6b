// Model identification and kinematic calibration with Ceres (issue 7).
//
// Dynamic identification. From samples (pose, twist, acceleration, tensions) fit
//   platform mass m, centre of mass c_B (platform frame), the inertia tensor I_B about the
//   centre of mass (platform frame), the cable density rho and, optionally, a constant wrench
//   bias w_b,
// so that the equation of motion of dynamics.hpp holds:  M(x) xddot + H + G = W t + w_b.
// The residual per sample is r = M xddot + H + G - W t - w_b (6: N, N m). The platform terms are
// the rigid-body equations of platform_mass_matrix / compute_dynamics (dynamics.cpp), written
// as a template over the Ceres scalar; the cable terms are linear in rho and taken from
// compute_dynamics itself (evaluated at rho = 1), so the fit uses exactly the plant's model.
// Parameterisation: m >= 0 and rho >= 0 (Ceres bounds); I_B = L L^T with L lower-triangular,
// diagonal exp(theta) > 0: I_B is symmetric positive definite by construction.
//
// Kinematic calibration. From cable lengths measured at many poses fit the frame anchors a_i
// (3 m parameters), optionally the platform anchors b_i (3 m) and the encoders' length offsets
// d_i (m; a reading is L_i(pose) + d_i):
//   - KinCalMode::MeasuredPoses: the poses are measured externally (exact inputs);
//   - KinCalMode::OffsetsOnly:   the poses are unknown (estimated jointly, one 6-DOF pose per
//                                sample); the anchors are taken as known unless asked for, and
//                                the offsets d_i are fitted (the encoders' unknown zero lengths).
//
// Every estimate is reported as value +- 1 sigma from ceres::Covariance (propagated to the
// reported parameters through the parameterisation's Jacobian). If sigmas of the measurements
// are given the residuals are whitened by them and the covariance is used as is; otherwise it
// is scaled by the reduced chi-square 2 cost / (N - p). Unidentifiable directions (singular
// values of the column-normalised Jacobian below rank_tolerance times the largest) are reported
// by the names of the parameters they involve, with sigma = +inf for those parameters.
// Honest status. A fit is reported as failed (IdResult::success false, failure_reason says why,
// and `cdpr identify` exits 3) when: Ceres' summary is not usable; a residual or Jacobian was
// not finite (at the solution, or Ceres logged a failed evaluation during the solve); the rank of
// the column-normalised Jacobian is below the parameter count; ceres::Covariance failed on a
// full-rank problem; or the residuals are far above the noise. "Far": with a given measurement
// sigma, a reduced chi-square above max_reduced_chi2 (default 9: an RMS residual 3x the stated
// sigma; noise alone gives 1 +- sqrt(2 / dof)); without a sigma, dynamics: the RMS of the
// whitened residual wrench above max_relative_residual (default 2 %) of the RMS of the whitened
// measured wrench W t (the model leaves 2 % of what the cables did unexplained: typically
// tensions that were not applied, e.g. commands to slack cables; a correct model on a
// noise-free 1 kHz log leaves ~0.01 %, so only gross misfits are caught: state the sigma for a
// test against the noise); kinematics: a length residual
// RMS above max_residual_rms_m (default 1 mm). With a robust loss the residual check judges
// the samples that are not outliers (the loss rejects those by design). Ceres' glog output is
// captured into IdResult::solver_log (the first fit initialises glog with file logging off and the
// stderr threshold at FATAL; messages logged outside a fit are forwarded to stderr as before).
// Limitation: the Cholesky parameterisation keeps I_B SPD but not the rigid-body triangle
// inequality I1 + I2 >= I3 that RobotModel checks; a fit on bad data can violate it (and then
// the identified model is rejected when a RobotModel is built from it).
//
// Fitting only, no I/O: the logs (CSV) are read by cdpr/io/ident_csv.hpp, and the estimates
// files (JSON) are written and read back by cdpr/io/ident_json.hpp.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cdpr/dynamics/dynamics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/types.hpp"
#include "cdpr/trajectory/trajectory.hpp"

namespace cdpr {

enum class RobustLoss { None, Huber, Cauchy };
/// "none", "huber", "cauchy"; false if unknown.
bool parse_robust_loss(const std::string& name, RobustLoss& out);
const char* to_string(RobustLoss loss);

/// One estimated parameter.
struct Estimate {
  std::string name;  ///< e.g. "mass_kg", "Ixy_kg_m2", "a3_y_m", "offset5_m"
  double value = 0.0;
  double sigma = 0.0;  ///< 1 sigma; +inf if not identifiable
  bool identifiable = true;
};

struct Identifiability {
  int num_parameters = 0;
  int rank = 0;
  /// Condition number of the column-normalised Jacobian (sigma_max / sigma_min); +inf if
  /// rank-deficient.
  double condition_number = 0.0;
  /// Parameters involved in a direction the data do not determine (empty if rank is full).
  std::vector<std::string> unidentifiable;
};

struct IdResult {
  /// The fit is trustworthy: every check of "Honest status" above passed. false: see
  /// failure_reason (the estimates are still filled, for diagnosis only).
  bool success = false;
  std::string failure_reason;  ///< empty on success; otherwise every failed check, "; "-joined
  bool solver_usable = false;  ///< Ceres' Summary::IsSolutionUsable()
  std::string message;         ///< Ceres' termination message
  /// Ceres' own log (glog) during the fit, one "W file:line] text" entry per message; captured
  /// here instead of being printed on stderr.
  std::vector<std::string> solver_log;
  /// Dynamics from a log: samples excluded (not fitted) because of slack / saturated cables
  /// (IdentificationLog of cdpr/io/ident_csv.hpp; set by the caller that read the log).
  int excluded_slack = 0, excluded_saturated = 0;
  std::vector<Estimate> estimates;
  Identifiability identifiability;
  bool covariance_ok = false;
  bool sigma_from_residuals = false;  ///< true: covariance scaled by the reduced chi-square
  double reduced_chi2 = 0.0;          ///< 2 cost / (N - p) of the plain (non-robust) residuals
  /// Dynamics: RMS of the whitened residual wrench / RMS of the whitened measured wrench W t
  /// (the fraction of what the cables did that the model leaves unexplained).
  double relative_residual = 0.0;
  int num_samples = 0;
  int num_residuals = 0;
  int iterations = 0;
  double time_s = 0.0;
  double initial_cost = 0.0, final_cost = 0.0;
  /// RMS of the raw residuals per component (dynamics: fx, fy, fz (N), nx, ny, nz (N m);
  /// kinematics: one per cable (m)).
  std::vector<double> residual_rms;
  /// Number of samples (dynamics) or lengths (kinematics) whose whitened residual exceeds
  /// outlier_threshold (in units of the scale): rejected by a robust loss.
  int num_outliers = 0;
  /// The nominal robot with the estimates substituted.
  RobotParams params;
  Vec6 bias = Vec6::Zero();  ///< dynamics with fit_bias: the wrench bias w_b
  const Estimate* find(const std::string& name) const;
};

// ---------------------------------------------------------------------------------------------
// Dynamics

/// One sample: pose, twist [v; w], acceleration [a; w_dot] (world frame) and the m tensions.
struct DynSample {
  double t_s = 0.0;
  Pose pose;
  Vec6 twist = Vec6::Zero();
  Vec6 accel = Vec6::Zero();
  VecM tensions_N;
};

struct DynIdOptions {
  CableOptions cables{true, false};  ///< the cable physics of the model being fitted
  bool fit_com = true;
  bool fit_inertia = true;
  bool fit_density = true;
  bool fit_bias = false;
  /// With a robust loss the fit first runs without it and restarts from that solution.
  RobustLoss loss = RobustLoss::None;
  double loss_scale = 3.0;  ///< in whitened units (multiples of the residual sigma)
  /// Sigma of the tension measurements (N). > 0: residual i is whitened by chol(sigma^2 W W^T)
  /// (the exact covariance of W t). 0: force and torque rows weighted by 1 and 1 / torque_arm_m.
  double tension_sigma_N = 0.0;
  double torque_arm_m = 0.1;  ///< scales torques to forces when tension_sigma_N = 0
  int num_threads = 1;
  int max_iterations = 100;
  double rank_tolerance = 1e-8;
  double outlier_threshold = 5.0;  ///< whitened residual norm above which a sample is an outlier
  double max_reduced_chi2 = 9.0;   ///< with tension_sigma_N > 0: above it the fit failed
  double max_relative_residual = 0.02;  ///< without a sigma: above it the fit failed
  bool validate(std::string* why) const;
};

/// Fits the dynamic parameters starting from `nominal` (which also supplies the anchors and
/// gravity). Throws ConfigError on invalid options or fewer samples than parameters; otherwise
/// returns a result (success false if Ceres failed).
IdResult identify_dynamics(const RobotModel& nominal, const std::vector<DynSample>& samples,
                           const DynIdOptions& options = {});

/// Exactly consistent samples of `truth` along `traj` at rate_hz: tensions t = W^+ (M xddot + H
/// + G - w_bias) (pseudo-inverse, so W t equals the wrench to rounding; may be negative).
std::vector<DynSample> synthesize_dynamics(const RobotModel& truth, const CableOptions& cables,
                                           const Trajectory& traj, double rate_hz,
                                           const Vec6& bias = Vec6::Zero());

// ---------------------------------------------------------------------------------------------
// Kinematic calibration

enum class KinCalMode { MeasuredPoses, OffsetsOnly };

struct KinSample {
  double t_s = 0.0;
  Pose pose;  ///< MeasuredPoses: the measured pose; OffsetsOnly: ignored (FK gives a guess)
  VecM L_m;   ///< the m measured lengths (encoder readings)
};

struct KinCalOptions {
  KinCalMode mode = KinCalMode::MeasuredPoses;
  bool fit_frame_anchors = true;  ///< default true for MeasuredPoses; see calibrate_kinematics
  bool fit_platform_anchors = false;
  bool fit_offsets = false;  ///< always on for OffsetsOnly
  RobustLoss loss = RobustLoss::None;
  double loss_scale = 3.0;      ///< whitened units
  double length_sigma_m = 0.0;  ///< > 0: residuals whitened by it
  int num_threads = 1;
  int max_iterations = 100;
  double rank_tolerance = 1e-8;
  double outlier_threshold = 5.0;
  double max_reduced_chi2 = 9.0;     ///< with length_sigma_m > 0: above it the fit failed
  double max_residual_rms_m = 1e-3;  ///< without a sigma: above it the fit failed
  bool validate(std::string* why) const;
};

/// Calibrates the anchors / offsets starting from `nominal`. OffsetsOnly always fits the offsets
/// (and the poses); set fit_frame_anchors = false there unless the anchors are wanted too (with
/// unknown poses a free frame leaves a 6-DOF gauge, reported as unidentifiable by name).
/// Throws ConfigError on invalid options or too few samples.
/// RMS over samples and cables of L_logged - L(robot, pose): how far the logged lengths are
/// from `robot`'s geometry at the logged poses. A dynamic fit trusts the anchors, and a wrong
/// geometry biases it without raising its residual, so `cdpr identify --fit dynamics` refuses
/// the fit when this is above the calibration's residual limit (3 sigma, else 1 mm).
double geometry_residual_rms_m(const RobotModel& robot, const std::vector<KinSample>& samples);

IdResult calibrate_kinematics(const RobotModel& nominal, const std::vector<KinSample>& samples,
                              const KinCalOptions& options = {});

// ---------------------------------------------------------------------------------------------
// Calibration chain

/// The geometry first, then the dynamics on it (`cdpr identify --fit all`).
struct ChainResult {
  IdResult kinematics;
  IdResult dynamics;  ///< not run (success false) when the calibration failed
  bool success = false;
  std::string failure_reason;
};

/// Calibrates the kinematics from `kin` (the measured poses' lengths), then fits the dynamics
/// from `dyn` with the calibrated anchors (frame, and platform anchors if fitted): the
/// structure matrix W of the dynamic residual is the calibrated one, so anchor errors do not
/// leak into the inertial parameters. Stops after a failed calibration.
ChainResult identify_chain(const RobotModel& nominal, const std::vector<KinSample>& kin,
                           const std::vector<DynSample>& dyn, const KinCalOptions& kin_options,
                           const DynIdOptions& dyn_options);

// ---------------------------------------------------------------------------------------------
// Excitation

/// Multi-sine excitation: each of x, y, z and the ZYX angles (yaw, pitch, roll) is
///   q_j(t) = q0_j + w(t) sum_k A_j / K sin(2 pi k f0 t + phi_jk),  k = 1..K,
/// with seeded phases and a quintic envelope w (0 -> 1 over ramp_s, 1 -> 0 over the last ramp_s)
/// so the motion starts and ends at rest at the centre. Pose, twist and acceleration are
/// analytic. The amplitudes are scaled down (by halving) until every sample on a 100 Hz grid is
/// wrench-feasible (tension_slack > 0 for the rigid-platform inverse dynamics).
struct ExcitationOptions {
  Vec3 center_m = Vec3(0.0, 0.0, -0.1);
  Vec3 amplitude_m = Vec3(0.2, 0.4, 0.1);
  Vec3 amplitude_rad = Vec3(0.3, 0.3, 0.3);  ///< yaw (z), pitch (y), roll (x)
  int harmonics = 4;
  double base_frequency_hz = 0.25;
  double duration_s = 12.0;
  double ramp_s = 1.0;
  unsigned long seed = 1;
  /// Only translation (no rotation): a degenerate excitation for tests.
  bool translation_only = false;
  bool validate(std::string* why) const;
};

struct Excitation {
  std::shared_ptr<const Trajectory> trajectory;
  double amplitude_scale = 1.0;   ///< the factor applied for feasibility
  double condition_number = 0.0;  ///< of the dynamic identification it gives (noise-free)
  Identifiability identifiability;
};

/// Builds the excitation for `robot` (feasibility with its limits) and reports the condition
/// number of dynamic identification from it (samples at 100 Hz, options' cable model).
Excitation make_excitation(const RobotModel& robot, const ExcitationOptions& options,
                           const DynIdOptions& id_options = {});

}  // namespace cdpr
