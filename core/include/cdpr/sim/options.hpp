// Options of the plant and of the simulator loop (the scenario's "plant" and "simulator").
#pragma once

#include <cstdint>
#include <string>

#include "cdpr/dynamics/cable_drive.hpp"
#include "cdpr/dynamics/disturbance.hpp"
#include "cdpr/dynamics/dynamics.hpp"
#include "cdpr/model/types.hpp"

namespace cdpr {

/// How the controller's tension command reaches the cable (docs/MODEL.md §Elastic cables and
/// winches): Ideal, the cable holds the commanded tension; Winch, the command drives a winch
/// with inertia, friction and a torque limit, and the cable tension follows from its stretch.
enum class DriveKind { Ideal, Winch };
const char* to_string(DriveKind d);

struct PlantOptions {
  CableOptions cables{true, false};  ///< the paper simulates the cable dynamics of eq. 6
  bool slack_cables = true;          ///< a cable cannot push: negative commands act as 0
  DisturbanceSpec disturbance;       ///< registry name and options (cdpr/dynamics/disturbance.hpp)
  DriveKind drive = DriveKind::Ideal;
  /// The cables' stiffness and the winches: the plant robot's, with a scenario's plant fields
  /// substituted (cdpr/io/scenario_json.hpp). Unset: the plant robot's own.
  bool drive_params_set = false;
  CableElasticity elasticity;
  WinchParams winch;
  /// The winch drive feeds the reflected drum inertia forward: motor force = command - J (n/r)^2
  /// times the reference's cable acceleration (on the controller's model).
  bool inertia_feedforward = true;
  /// Coulomb friction is tau_c n/r tanh(ldot / v_s): v_s (m/s) > 0 smooths the sign function.
  double coulomb_smoothing_m_s = 1e-3;
};

/// The drive of a run: the plant robot's stiffness and winches (or the scenario's, when
/// drive_params_set), the cable model's elasticity and the drive kind. Throws ConfigError when
/// they do not fit together: a winch on inextensible cables, or a winch without inertia.
DriveModel resolve_drive_model(const RobotModel& truth, const PlantOptions& plant);

/// The shortest control period and plant step accepted (s): below it the step counts of a
/// second of motion leave the range where double time stamps stay exact to the step.
inline constexpr double kMinControlPeriod_s = 1e-7;

/// The most RK4 steps of a run unless explicitly allowed (`cdpr simulate --force`,
/// `cdpr study --force` raise SimOptions::max_steps to kMaxStepsForced).
inline constexpr double kMaxStepsDefault = 1e9;
inline constexpr double kMaxStepsForced = 1e12;

/// Where the controllers' pose and twist come from (docs/MODEL.md §State estimation):
/// TruePose, the plant's state (with the optional pose noise of sampled control);
/// ForwardKinematics, forward kinematics of the encoder lengths on the controller's model, and
/// a twist from a low-pass differentiator (sampled control) or J^+ Ldot (continuous control).
enum class EstimatorKind { TruePose, ForwardKinematics };
/// "true_pose", "forward_kinematics".
const char* to_string(EstimatorKind e);

struct SimOptions {
  double dt_s = 5e-5;             ///< RK4 step (continuous control); upper bound when sampled
  double t_end_s = -1;            ///< < 0: the trajectory's recommended end (helix: T + 0.5 s)
  bool sampled = false;           ///< false: controller at every RK4 stage
  double rate_hz = 1000.0;        ///< sampled: control rate; the plant step is h = T/ceil(T/dt_s)
  int delay_samples = 0;          ///< sampled: the controller sees the measurement of d samples ago
  double noise_length_m = 0.0;    ///< Gaussian sigma on measured lengths (sampled only)
  double noise_position_m = 0.0;  ///< sigma per axis on measured position (sampled only)
  double noise_rotation_rad = 0.0;    ///< sigma per axis of a world-frame rotation (sampled only)
  double encoder_resolution_m = 0.0;  ///< length quantum (sampled only), 0: none
  std::uint64_t seed = 1;
  /// The pose estimator. noise_position_m and noise_rotation_rad apply to TruePose only: with
  /// ForwardKinematics the pose comes from the (noisy, quantised) lengths.
  EstimatorKind estimator = EstimatorKind::TruePose;
  /// ForwardKinematics in sampled control: the differentiator's natural frequency (Hz, > 0,
  /// below the Nyquist rate rate_hz / 2) and damping ratio (> 0); its low-frequency group
  /// delay is 2 zeta / omega (1.13 ms at the defaults).
  double velocity_bandwidth_hz = 200.0;
  double velocity_damping = 0.7071;
  Vec3 offset_position_m = Vec3::Zero();  ///< initial pose = reference(0) offset by these
  Vec3 offset_rotation_rad = Vec3::Zero();
  double diverge_position_m = 0.05;  ///< a position error above this stops the run
  double diverge_rotation_rad = 0.5;
  double log_rate_hz = 1000.0;          ///< <= 0: no log rows
  bool progress = false;                ///< progress on stderr
  double max_steps = kMaxStepsDefault;  ///< a longer run is a ConfigError before it starts
  /// Also compute the linearised spectral radius of the sampled loop at this rate and gains
  /// (cdpr/sim/stability.hpp) into SimResult::spectral_radius: a study over gain scale x rate
  /// then maps the linear verdict beside the simulated class.
  bool linear_analysis = false;
  /// Check the true pose for cable-cable and cable-platform interference at every step
  /// (cdpr/workspace/interference.hpp, every cable of radius interference_cable_radius_m, or of
  /// half its own diameter in the robot file when that is 0, the platform the cube of half size
  /// platform_half_size_m) into SimResult::interference. Off by default: it costs an inverse
  /// kinematics and a check per step.
  bool check_interference = false;
  double interference_cable_radius_m = 0.0;

  bool validate(std::string* why) const;
};

}  // namespace cdpr
