// Set-up of a run (the first part of the Simulator): everything that is fixed before the first
// step and that an invalid scenario is refused on. Internal to core/src/sim/.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "cdpr/sim/scenario.hpp"

namespace cdpr::detail {

struct SimPlan {
  double t_end_s = 0.0;      ///< where the run ends
  double h_s = 0.0;          ///< the RK4 step
  int steps_per_sample = 1;  ///< plant steps per control period (1 in continuous control)
  long n_steps = 0;          ///< RK4 steps of the whole run
  long log_every = 0;        ///< a log row every this many steps (0: no log)
  long force_every = 1;      ///< the internal-force metric every this many steps
  ControllerConfig cfg;      ///< the scenario's, with the "auto" gain scale resolved
  DriveModel drive;          ///< the plant's cables and winches
  double spectral_radius = std::numeric_limits<double>::quiet_NaN();  ///< linear_analysis
  std::string linear_analysis_untrusted;                              ///< its reason, if none
  std::vector<std::string> linear_analysis_notes;                     ///< its assumptions
};

/// Validates the scenario and plans the run. Throws ConfigError (naming the field) when the
/// scenario is invalid or the run would exceed a work limit (steps, log rows).
SimPlan plan_simulation(const Scenario& sc);

}  // namespace cdpr::detail
