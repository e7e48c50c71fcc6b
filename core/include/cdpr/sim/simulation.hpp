// Closed-loop simulation: plant (true model) + controller (its own model) + trajectory.
//
// Continuous control (default, as in the paper): the controller is evaluated at every RK4
// stage with exact measurements. Sampled control: the controller runs at a fixed rate with
// zero-order hold, optionally with Gaussian noise on lengths and pose and encoder quantisation
// of lengths (velocities are measured without noise).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/dynamics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/trajectory/trajectory.hpp"

namespace cdpr {

/// Disturbance wrench profiles w_d(t) (world frame, N and N m).
struct DisturbanceConfig {
  enum class Type { None, Constant, Sine, Step, Random };
  Type type = Type::None;
  Vec6 amplitude = Vec6::Zero();  ///< per DOF; Random: the RMS of each component
  double frequency_hz = 1.0;      ///< Sine
  double start_s = 0.0;           ///< Step (and the others start at 0)
  double bandwidth_hz = 5.0;      ///< Random: frequencies drawn uniformly in (0, bandwidth]
  std::uint64_t seed = 1;         ///< Random
};

/// Band-limited random disturbances are a sum of kComponents sinusoids per DOF with seeded
/// frequencies and phases: smooth (RK4 keeps its order), reproducible, allocation-free.
class Disturbance {
 public:
  static constexpr int kComponents = 16;
  explicit Disturbance(const DisturbanceConfig& c);
  Vec6 at(double t_s) const;
  const DisturbanceConfig& config() const { return c_; }

 private:
  DisturbanceConfig c_;
  double freq_[6][kComponents] = {};
  double phase_[6][kComponents] = {};
};

struct PlantOptions {
  CableOptions cables{true, false};  ///< the paper simulates the cable dynamics of eq. 6
  bool slack_cables = true;          ///< a cable cannot push: negative commands act as 0
  DisturbanceConfig disturbance;
};

struct SimOptions {
  double dt_s = 5e-5;    ///< RK4 step (continuous control); upper bound when sampled
  double t_end_s = -1;   ///< < 0: the trajectory's recommended end (helix: T + 0.5 s)
  bool sampled = false;  ///< false: controller at every RK4 stage
  double rate_hz = 1000.0;
  double noise_length_m = 0.0;        ///< Gaussian sigma on measured lengths (sampled only)
  double noise_position_m = 0.0;      ///< sigma per axis on measured position (sampled only)
  double noise_rotation_rad = 0.0;    ///< sigma per axis of a world-frame rotation (sampled only)
  double encoder_resolution_m = 0.0;  ///< length quantum (sampled only), 0: none
  std::uint64_t seed = 1;
  Vec3 offset_position_m = Vec3::Zero();  ///< initial pose = reference(0) offset by these
  Vec3 offset_rotation_rad = Vec3::Zero();
  double diverge_position_m = 0.05;  ///< a position error above this stops the run
  double diverge_rotation_rad = 0.5;
  double log_rate_hz = 1000.0;  ///< <= 0: no log rows
  bool progress = false;        ///< progress on stderr

  bool validate(std::string* why) const;
};

/// A complete, validated simulation set-up. The models and trajectory are shared read-only.
struct Scenario {
  std::shared_ptr<const RobotModel> plant_robot;       ///< the "true" robot
  std::shared_ptr<const RobotModel> controller_robot;  ///< the controller's model
  ControllerConfig controller;
  std::shared_ptr<const Trajectory> trajectory;
  PlantOptions plant;
  SimOptions sim;
};

/// Per docs/MODEL.md §Metrics: per DOF [x, y, z (m), theta_x, theta_y, theta_z (deg)].
struct Metrics {
  Vec6 rms = Vec6::Zero();                            ///< sqrt((1/T) int e^2 dt)
  Vec6 max = Vec6::Zero();                            ///< max |e|
  double rms_position_m = 0, max_position_m = 0;      ///< Euclidean norm of the position error
  double rms_rotation_deg = 0, max_rotation_deg = 0;  ///< norm of the rotation-vector error
  double min_tension_N = 0, max_tension_N = 0;        ///< commanded, over every step
  double time_below_min_s = 0;                        ///< time with some command below t_min
  long td_infeasible_steps = 0;                       ///< steps whose wrench request was infeasible
  double simulated_s = 0;                             ///< time actually simulated
};

enum class RunStatus { Ok, Diverged };
const char* to_string(RunStatus s);

struct LogRow {
  double t_s;
  Pose desired, actual;
  Vec6 error;  ///< pose error (m, rad)
  VecM L_m;
  VecM tensions_N;
  unsigned flags;
};

struct SimResult {
  RunStatus status = RunStatus::Ok;
  double t_diverged_s = -1.0;
  std::string diverged_reason;
  Metrics metrics;
  std::vector<LogRow> log;
  long steps = 0;
  double wall_s = 0.0;
};

/// Runs one closed-loop simulation. Throws only on an invalid scenario (before the loop).
SimResult simulate(const Scenario& scenario);

/// Log as CSV (t, desired and actual pose, error, lengths, tensions, flags), written to a
/// temporary file and renamed, so a reader never sees a half-written file.
void write_log_csv(const SimResult& r, int num_cables, const std::string& path);
nlohmann::json metrics_to_json(const SimResult& r);

/// Writes `content` to `path` atomically (temp file in the same folder, then rename).
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace cdpr
