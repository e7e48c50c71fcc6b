// The continuous loop (docs/MODEL.md §Simulator): the controller at every RK4 stage, with exact
// measurements or the estimator's pose, as in the paper.
#include "measure.hpp"
#include "simulator_run.hpp"

namespace cdpr::detail {

const Measurement& SimRun::measure_continuous(const StateVec& xs, const DriveStateVec& zs) {
  const PlantState s = unpack(xs);
  measure_exact(truth, s, dyn.kin, y);
  if (winch) {
    L_true = y.L;
    Ldot_true = y.Ldot;
  }
  read_encoders(zs);
  if (!estimate) return y;
  y_est.L = y.L;
  y_est.Ldot = y.Ldot;
  estimator.evaluate(y_est, s.pose());
  return y_est;
}

const ControlOutput& SimRun::command_at(double t, const StateVec& xs, const DriveStateVec& zs) {
  const Measurement& seen_now = measure_continuous(xs, zs);
  update_feedforward(t);
  return ctrl->compute(seen_now, refs.at(t));
}

void SimRun::continuous_rhs(double t, const StateVec& xs, const DriveStateVec& zs, StateVec& dx,
                            DriveStateVec& dz) {
  const bool at_start = capture;
  const ControlOutput& out = command_at(t, xs, zs);
  if (capture) {
    first = out;
    capture = false;
  }
  apply(out.tensions_N);
  if (drives.own_plant()) {
    drive_rhs(t, xs, zs, dx, dz, true, at_start);
    return;
  }
  dz.resize(0);
  // y holds xs's exact pose and twist, and dyn.kin its kinematics (command_at).
  plant.derivative(xs, y.pose, y.twist, applied, dist->at(t), dyn, dx, true);
}

// The cables pull with the tension of their stretch (or their catenary's end force); the motors
// drive the drums.
void SimRun::drive_rhs(double t, const StateVec& xs, const DriveStateVec& zs, StateVec& dx,
                       DriveStateVec& dz, bool measured, bool at_start) {
  if (measured) {
    plant.derivative(xs, y.pose, y.twist, zs, drives, applied, lddot_ref, dist->at(t), dyn, dx, dz,
                     cable_tension, motor_force, true);
  } else {
    const PlantState s = unpack(xs);
    plant.derivative(xs, s.pose(), s.twist(), zs, drives, applied, lddot_ref, dist->at(t), dyn, dx,
                     dz, cable_tension, motor_force, false);
  }
  if (at_start) {
    tension_at_start = cable_tension;
    capture = false;
  }
}

}  // namespace cdpr::detail
