#include "cdpr/sim/result.hpp"

#include <cstdio>

namespace cdpr {

const char* to_string(RunStatus s) { return s == RunStatus::Ok ? "ok" : "diverged"; }

const char* to_string(StabilityClass c) {
  switch (c) {
    case StabilityClass::Stable:
      return "stable";
    case StabilityClass::LimitCycle:
      return "limit_cycle";
    case StabilityClass::Diverged:
      return "diverged";
  }
  return "?";
}

const char* to_string(DivergenceReason r) {
  switch (r) {
    case DivergenceReason::None:
      return "";
    case DivergenceReason::NonFiniteState:
      return "non-finite state";
    case DivergenceReason::PositionBound:
      return "position error above bound";
    case DivergenceReason::RotationBound:
      return "rotation error above bound";
    case DivergenceReason::NoCableEquilibrium:
      return "no catenary equilibrium";
  }
  return "?";
}

std::string SimResult::report() const {
  char buf[256];
  if (status == RunStatus::Diverged)
    std::snprintf(buf, sizeof buf, "diverged at t = %.4g s (%s) after %ld steps", t_diverged_s,
                  to_string(diverged_reason), steps);
  else if (stability.cls == StabilityClass::LimitCycle)
    std::snprintf(buf, sizeof buf,
                  "limit_cycle (%s): %ld steps, max |e_p| = %.3e m, max |e_R| = %.3e deg, "
                  "tensions [%.2f, %.2f] N",
                  stability.reason.c_str(), steps, metrics.max_position_m, metrics.max_rotation_deg,
                  metrics.min_tension_N, metrics.max_tension_N);
  else
    std::snprintf(buf, sizeof buf,
                  "stable: %ld steps, max |e_p| = %.3e m, max |e_R| = %.3e deg, tensions [%.2f, "
                  "%.2f] N",
                  steps, metrics.max_position_m, metrics.max_rotation_deg, metrics.min_tension_N,
                  metrics.max_tension_N);
  std::string out = buf;
  if (interference.checked > 0) {
    std::snprintf(buf, sizeof buf, ", interference in %ld of %ld steps (closest cables %.3e m)",
                  interference.samples, interference.checked, interference.min_cable_distance_m);
    out += buf;
  }
  if (metrics.td_rate_limit_dropped >= 0) {
    std::snprintf(buf, sizeof buf, ", tension rate limit dropped in %ld calls",
                  metrics.td_rate_limit_dropped);
    out += buf;
  }
  if (estimator.calls > 0) {
    std::snprintf(buf, sizeof buf,
                  ", pose estimate RMS %.3e m, %.3e deg (FK %.3g us, %.3g iterations, %ld failed)",
                  estimator.rms_position_m, estimator.rms_rotation_deg, estimator.mean_fk_us,
                  estimator.mean_iterations, estimator.failed);
    out += buf;
  }
  return out;
}

}  // namespace cdpr
