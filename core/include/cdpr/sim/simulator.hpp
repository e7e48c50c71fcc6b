// The closed-loop simulation as an object that a host program steps (docs/MODEL.md §Simulator).
//
// Like Ruckig's online generator it is stateful: built once from a Scenario (every check made
// there), then reset() and step() until done(), or run() to the end. simulate(scenario) of
// cdpr/sim/simulation.hpp is `Simulator(scenario).run()` and gives the same result bit for bit.
//
//   cdpr::Simulator sim(scenario);
//   while (sim.step() == cdpr::StepStatus::Running) {
//     const cdpr::PlantState s = sim.state();   // the plant after the step
//     ...
//   }
//   const cdpr::SimResult& r = sim.result();
//
// One step() is one control period in sampled control (simulator.control.mode "sampled": the
// k = ceil(T / dt_s) plant steps of one sample), and one RK4 plant step in continuous control.
// The last step also records the end of the run, so done() holds after it.
//
// The controller can sit outside: set_command(t) makes the host's tensions the command from
// the next step on (zero-order hold over the step, in either mode), in place of the scenario's
// controller. The host reads what a controller would see with measurement(). The built-in
// controller is still built: it supplies the first command that pre-stretches elastic cables.
// The record of the end time then holds the host's last command (the built-in controller would
// compute one more there, which never acts on the plant).
//
// step() neither allocates nor throws (a test guards it); the constructor throws ConfigError on
// an invalid scenario, before any step. A Simulator is not shared between threads.
#pragma once

#include <atomic>
#include <memory>

#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/plant.hpp"
#include "cdpr/sim/result.hpp"
#include "cdpr/sim/scenario.hpp"

namespace cdpr {

enum class StepStatus {
  Running,    ///< more steps to go
  Finished,   ///< the run reached its end time
  Diverged,   ///< stopped: see result().diverged_reason
  Cancelled,  ///< run() saw its cancellation flag; result() holds the steps so far
};
/// "running", "finished", "diverged", "cancelled".
const char* to_string(StepStatus s);

class Simulator {
 public:
  /// Checks the scenario and plans the run (step size, step counts, the "auto" gain scale and
  /// the optional linear analysis), then reset(). Throws ConfigError on an invalid scenario.
  explicit Simulator(const Scenario& scenario);
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Back to t = 0: a fresh controller, plant, disturbance, estimator and noise seed, the metrics
  /// cleared, the controller inside again. Two runs after reset() are identical.
  void reset();
  /// Advances one control period (sampled) or one plant step (continuous); see the header note.
  /// At the end, or after a divergence, it does nothing and returns the final status.
  StepStatus step();
  /// Steps to the end. With `cancel`, it stops (status Cancelled) within one step of the flag
  /// becoming true.
  StepStatus run(const std::atomic<bool>* cancel = nullptr);
  StepStatus status() const;
  bool done() const { return status() != StepStatus::Running; }

  /// The result so far (the metrics over the recorded steps); final once done().
  const SimResult& result();
  /// Moves the result out (the simulator must be reset() before stepping again).
  SimResult take_result();

  double time_s() const;            ///< the plant's time (s)
  double end_time_s() const;        ///< where the run ends (s)
  double plant_step_s() const;      ///< h: the RK4 step
  double control_period_s() const;  ///< the time one step() advances
  long plant_steps() const;         ///< RK4 steps taken since reset()

  /// The plant's state at time_s().
  PlantState state() const;
  /// The reference at time_s().
  const Reference& reference();
  /// What a controller at time_s() is given: in sampled control the (noisy, delayed, estimated)
  /// sample that the next step() computes its command from; in continuous control the exact
  /// measurement (or the estimator's) at the current state; with the forward-kinematics
  /// estimator that is one more solve (it moves the estimator's warm start).
  const Measurement& measurement();
  /// The command of the last step (before slack clipping), N; m entries. Zeros before the first.
  const VecM& commanded_tensions() const;
  /// What the plant applied at the start of the last step (slack cables: negative commands as 0;
  /// winches: the cables' tension from their stretch), N.
  const VecM& applied_tensions() const;

  /// From the next step on, `tensions_N` (m entries, finite) is the command, held over the step
  /// (the built-in controller is no longer called). Throws std::invalid_argument on a wrong size
  /// or a non-finite entry. Metrics count it as the command; its internal force is not measured.
  void set_command(const VecM& tensions_N);
  /// Back to the scenario's controller from the next step on.
  void use_internal_controller();
  bool external_control() const;

  /// The scenario's controller (rebuilt by reset()).
  const Controller& controller() const;
  const Scenario& scenario() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace cdpr
