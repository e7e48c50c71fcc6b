// The metrics of a run (docs/MODEL.md §Metrics), the optional interference check and the log,
// recorded once per plant step by the Simulator. Internal to core/src/sim/.
#pragma once

#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/plant.hpp"
#include "cdpr/sim/result.hpp"
#include "cdpr/sim/scenario.hpp"
#include "cdpr/workspace/interference.hpp"
#include "sim_plan.hpp"

namespace cdpr::detail {

class MetricsRecorder {
 public:
  /// Writes into `r` (metrics, interference, log), which must outlive the recorder.
  MetricsRecorder(const Scenario& sc, const SimPlan& plan, bool own_plant, SimResult& r);

  /// Step k at t = k h: the state `x`, its reference, and the command `out` in force from t.
  /// `tension_at_start` is what the cables pulled with at t when the drive has its own plant
  /// (winches, sag); `kin_log` is scratch for the log row's lengths. Returns the pose error.
  Vec6 record(long k, double t, const StateVec& x, const Reference& ref, const ControlOutput& out,
              const VecM& tension_at_start, KinematicsData& kin_log);
  /// The RMS figures over the `steps` plant steps recorded.
  void finish(long steps);

 private:
  void check_interference(const PlantState& s);
  void log_row(double t, const PlantState& s, const Reference& ref, const Vec6& e,
               const ControlOutput& out, const VecM& tension_at_start, KinematicsData& kin_log);

  const RobotModel& truth_;
  const SimOptions& o_;
  const SimPlan& plan_;
  const VecM& tmin_limit_;  ///< the controller model's t_min, per cable
  bool own_plant_, slack_;
  SimResult& r_;
  KinematicsData kin_true_;          ///< the internal-force metric's
  KinematicsData kin_interference_;  ///< the interference check's
  InterferenceOptions interference_options_;
  Vec6 sum_sq_ = Vec6::Zero();
  double sum_p2_ = 0.0, sum_r2_ = 0.0, sum_f2_ = 0.0, weight_total_ = 0.0;
  long force_samples_ = 0;
};

}  // namespace cdpr::detail
