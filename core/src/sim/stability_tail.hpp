// The stability class of a run (docs/MODEL.md §Stability) from its tail: the last quarter of the
// simulated time, sampled at the control samples (every plant step in continuous control).
// Internal to core/src/sim/.
#pragma once

#include <cmath>

#include "cdpr/control/controller.hpp"
#include "cdpr/sim/result.hpp"

namespace cdpr::detail {

class StabilityTail {
 public:
  /// `v` receives the tail statistics and the class; it must outlive this.
  StabilityTail(double t_end_s, StabilityVerdict& v);
  /// Sampling may go on after classify() (a snapshot of a run in progress).
  /// One control sample at t with pose error e (m, rad) and the command in force.
  void sample(double t, const Vec6& e, const ControlOutput& out);
  /// The class: diverged when `diverged` (with `reason`), else limit cycle or stable.
  void classify(bool diverged, const char* reason);

 private:
  StabilityVerdict& v_;
  Vec6 e_prev1_ = Vec6::Zero(), e_prev2_ = Vec6::Zero();
  int e_have_ = 0;
  double e_p_ = 0, e_r_ = 0, d2_p_ = 0, d2_r_ = 0;
  long n_ = 0, d2_n_ = 0;
  double tmin_ = INFINITY;  ///< the lowest command in the tail so far
  long negative_ = 0;       ///< tail samples with a command below 0 N
};

}  // namespace cdpr::detail
