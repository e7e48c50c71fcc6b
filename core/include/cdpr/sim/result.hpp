// What a simulation returns: status, metrics (paper Figs. 5 and 7) and the decimated log.
#pragma once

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
  double simulated_s = 0;                             ///< time actually simulated
};

enum class RunStatus { Ok, Diverged };
const char* to_string(RunStatus s);

/// Why a run was stopped (None while it runs or when it finished).
enum class DivergenceReason { None, NonFiniteState, PositionBound, RotationBound };
/// "non-finite state", "position error above bound", "rotation error above bound", "".
const char* to_string(DivergenceReason r);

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

struct SimResult {
  RunStatus status = RunStatus::Ok;
  double t_diverged_s = -1.0;
  DivergenceReason diverged_reason = DivergenceReason::None;
  Metrics metrics;
  std::vector<LogRow> log;
  long steps = 0;
  double wall_s = 0.0;

  /// One line in the style of Ceres' Summary::BriefReport(): status, why, when, main errors.
  std::string report() const;
};

}  // namespace cdpr
