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
// Limitation: the Cholesky parameterisation keeps I_B SPD but not the rigid-body triangle
// inequality I1 + I2 >= I3 that RobotModel checks; a fit on bad data can violate it (and then
// the identified model is rejected when a RobotModel is built from it).
//
// Log CSV format (read_identification_log). A header row names the columns, any order, extra
// columns ignored; blank lines and lines starting with '#' are skipped; rows are counted from 1
// (the header). Units are SI. The simulator's log.csv (write_log_csv) is a valid log.
//   t_s                                   time (s), strictly increasing
//   x_m, y_m, z_m, qw, qx, qy, qz         platform pose, p = OG (m) and ^A q_B (w first)
//   t1_N .. tm_N                          cable tensions (N)          [dynamics]
//   vx_m_s, vy_m_s, vz_m_s, wx_rad_s, wy_rad_s, wz_rad_s
//                                         optional twist (world frame), all six or none
//   ax_m_s2, ay_m_s2, az_m_s2, alphax_rad_s2, alphay_rad_s2, alphaz_rad_s2
//                                         optional acceleration (world frame), all or none
//   L1_m .. Lm_m                          measured cable lengths (m)  [kinematics]
// Missing twist / acceleration are differentiated from the poses by a local quadratic
// least-squares fit over +-half_window samples (non-uniform times allowed; the rotation through
// log(R_j R_k^T), whose first and second derivatives at t_k are exactly omega and omega_dot).
// The first and last half_window rows are then dropped.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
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
  bool success = false;  ///< Ceres reported a usable solution
  std::string message;   ///< Ceres' termination message
  std::vector<Estimate> estimates;
  Identifiability identifiability;
  bool covariance_ok = false;
  bool sigma_from_residuals = false;  ///< true: covariance scaled by the reduced chi-square
  double reduced_chi2 = 0.0;          ///< 2 cost / (N - p) of the plain (non-robust) residuals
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
  bool validate(std::string* why) const;
};

/// Calibrates the anchors / offsets starting from `nominal`. OffsetsOnly always fits the offsets
/// (and the poses); set fit_frame_anchors = false there unless the anchors are wanted too (with
/// unknown poses a free frame leaves a 6-DOF gauge, reported as unidentifiable by name).
/// Throws ConfigError on invalid options or too few samples.
IdResult calibrate_kinematics(const RobotModel& nominal, const std::vector<KinSample>& samples,
                              const KinCalOptions& options = {});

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

/// Writes a trajectory CSV (trajectory.hpp format with twist and acceleration columns) sampled
/// at rate_hz, for use as {"type": "csv"} in a scenario.
void write_trajectory_csv(const Trajectory& traj, double rate_hz, const std::string& path);

// ---------------------------------------------------------------------------------------------
// Logs and results

struct IdentificationLog {
  std::vector<DynSample> dynamics;    ///< empty if the log has no tension columns
  std::vector<KinSample> kinematics;  ///< empty if the log has no length columns
  bool had_derivatives = false;
};

/// Reads a log CSV (format at the top of this file). num_cables fixes the t_i_N / L_i_m
/// columns. need_dynamics / need_kinematics: the columns required. Throws ConfigError naming
/// the file, the row and column and what was expected.
IdentificationLog read_identification_log(const std::string& path, int num_cables,
                                          bool need_dynamics, bool need_kinematics,
                                          int half_window = 2);

/// JSON of a result: {"kind", "success", "estimates": {name: {"value", "sigma", "identifiable"}},
/// "identifiability", "residuals", ..., "model": {mass_kg, com_platform_m, inertia_kg_m2,
/// cable_density_kg_per_m, frame_anchors_m, platform_anchors_m}}.
nlohmann::json result_to_json(const IdResult& r, const std::string& kind);

/// `base` with the fields of an estimates file's "model" object substituted (the form written
/// by result_to_json / `cdpr identify`; also a {"dynamics": {...}, "kinematics": {...}} pair).
/// Throws ConfigError "<source>: model.<field>: ..." on bad content.
RobotParams apply_identified(const RobotParams& base, const nlohmann::json& estimates,
                             const std::string& source);

}  // namespace cdpr
