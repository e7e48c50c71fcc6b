// The state of one run of a Simulator, rebuilt by reset(), and the loop's parts: the sampled
// loop (sampled_loop.cpp), the continuous loop (continuous_loop.cpp) and what both share
// (simulator.cpp). Set-up is sim_plan.cpp, the metrics metrics_recorder.cpp and the stability
// class stability_tail.cpp. Internal to core/src/sim/.
#pragma once

#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "cdpr/dynamics/plant.hpp"
#include "cdpr/io/progress.hpp"
#include "cdpr/sim/estimator.hpp"
#include "cdpr/sim/simulator.hpp"
#include "metrics_recorder.hpp"
#include "sim_plan.hpp"
#include "stability_tail.hpp"

namespace cdpr::detail {

/// The reference at t. A trajectory is a pure function of t: RK4 stages 2 and 3 share a time,
/// the recorder asks again for the step start, and the next step starts at this step's last
/// stage time whenever k h + h == (k + 1) h exactly. Three slots hold all of them.
class ReferenceCache {
 public:
  explicit ReferenceCache(const Trajectory& traj) : traj_(&traj) {}
  const Reference& at(double t) {
    for (int i = 0; i < 3; ++i)
      if (time_[i] == t) return slot_[i];
    Reference& slot = slot_[next_];
    traj_->evaluate(t, slot);
    slot.t_s = t;
    time_[next_] = t;
    next_ = (next_ + 1) % 3;
    return slot;
  }

 private:
  const Trajectory* traj_;
  double time_[3] = {NAN, NAN, NAN};
  Reference slot_[3];
  int next_ = 0;
};

struct SimRun {
  SimRun(const Scenario& sc, const SimPlan& plan);
  SimRun(const SimRun&) = delete;
  SimRun& operator=(const SimRun&) = delete;

  // --- shared by both loops (simulator.cpp) ---
  /// The encoders' reading at drum state zs, after measure_exact filled y with true lengths.
  void read_encoders(const DriveStateVec& zs);
  /// lddot_ref at t for the winch's inertia feedforward.
  void update_feedforward(double t);
  /// The command `cmd` reaches the plant (slack cables cannot push).
  void apply(const VecM& cmd);
  /// Elastic cables start stretched by the distributed tensions of a first command.
  void prestretch();
  /// Records step k (at t, the state x_prev before the step) and checks for divergence; false
  /// when the run stopped.
  bool finish_iteration(double t, const StateVec& x_prev);
  /// One pass of the loop at index k (sampled or continuous), then ++k; false when it stopped.
  bool iterate();
  /// The command at step k's start and the RK4 step (no metrics); the state before it in x_prev.
  void integrate(double t, StateVec& x_prev);

  // --- the whole-loop linearisation (stability.cpp; docs/MODEL.md §Whole-loop stability) ---
  // Sampled control only. The loop's state between two samples, in coordinates about the pose
  // `about` (a pose as dp and log(R R_about^T), so that every coordinate is free): the plant
  // (12), the drums (drives.state_size()), the last applied tensions (m, elastic cables: the
  // encoders read the stretch under them), the estimator (PoseEstimator::kLoopStates), the d
  // pending samples, newest first (pose 6, twist 6, L m, Ldot m each) and the controller's
  // exposed states. Noise, quantisation and the run's metrics play no part.
  int loop_state_size() const;
  /// The blocks of that state, in order: (name, size).
  std::vector<std::pair<std::string, int>> loop_state_blocks() const;
  void save_loop_state(const Pose& about, double* out) const;
  /// Sets every state; the next period_map() starts with a sample, and the controller integrates
  /// its states over one period as in a run.
  void load_loop_state(const Pose& about, const double* in);
  /// Takes the sample at t = 0 and makes every pending sample equal to it: the operating point
  /// of a frozen reference (the loop at rest, the delay line full).
  void prime_for_analysis();
  /// One control period from the loaded state: sample, command, the RK4 steps.
  void period_map();
  /// Whether the controller's states are part of the loop state (StateInterface::Exposed).
  bool controller_exposed() const;
  void finalise();

  // --- the sampled loop (sampled_loop.cpp) ---
  /// Takes the sample at t (noise, quantisation, estimator, delay line) once per sample index.
  void take_sample(double t);
  /// At a sample index: the sample and the command held until the next one.
  void sampled_command(double t);
  void sampled_rhs(double t, const StateVec& xs, const DriveStateVec& zs, StateVec& dx,
                   DriveStateVec& dz);

  // --- the continuous loop (continuous_loop.cpp) ---
  /// Measures (xs, zs) exactly (or through the estimator) into y / y_est; returns what the
  /// controller sees.
  const Measurement& measure_continuous(const StateVec& xs, const DriveStateVec& zs);
  /// The controller at (t, xs, zs).
  const ControlOutput& command_at(double t, const StateVec& xs, const DriveStateVec& zs);
  void continuous_rhs(double t, const StateVec& xs, const DriveStateVec& zs, StateVec& dx,
                      DriveStateVec& dz);
  /// The drive's own plant (winches, sag) at (xs, zs); `measured`: y holds xs's pose and twist
  /// and dyn.kin its kinematics; `at_start`: the step's first stage (its cable tensions are
  /// what the metrics log as applied).
  void drive_rhs(double t, const StateVec& xs, const DriveStateVec& zs, StateVec& dx,
                 DriveStateVec& dz, bool measured, bool at_start);

  const Scenario& sc;
  const SimPlan& plan;
  const RobotModel& truth;
  const SimOptions& o;
  const int m;
  const CableDrives drives;
  const bool winch, estimate;
  Plant plant;
  std::unique_ptr<Controller> ctrl;
  std::unique_ptr<Disturbance> dist;
  DynamicsData dyn;
  KinematicsData kin_meas;
  KinematicsData kin_ff;
  Measurement y, y_est;
  PoseEstimator estimator;
  const int delay;                ///< sampled control: samples of measurement delay
  std::vector<Measurement> ring;  ///< the last delay + 1 samples
  long sample_index = 0;
  long sampled_k = -1;                ///< the step index of the last sample taken
  const Measurement* seen = nullptr;  ///< the sample the controller is given
  ReferenceCache refs;
  Reference ref_ff;
  Reference ref_start;
  std::mt19937_64 rng;
  std::normal_distribution<double> gauss{0.0, 1.0};
  StateVec x;
  DriveStateVec z;
  VecM fk_lengths;  ///< the estimator's stretch-compensated lengths (elastic cables)
  VecM held, applied, cable_tension, motor_force, lddot_ref, tension_at_start, L_true, Ldot_true;
  ControlOutput first;   ///< the command at the start of each step, for the metrics
  bool capture = false;  ///< the first RK4 stage of a step is the command at the step start
  bool external = false;
  ControlOutput external_out;  ///< the host's command (set_command)
  SimResult r;
  MetricsRecorder rec;
  StabilityTail tail;
  long k = 0;
  StepStatus status = StepStatus::Running;
  bool finalised = false;
  std::chrono::steady_clock::time_point wall0;
  std::unique_ptr<Progress> progress;  ///< o.progress: "simulate: 35.6% (t = ...)" on stderr
};

}  // namespace cdpr::detail
