// Closed-loop simulation: plant (true model) + controller (its own model) + trajectory.
//
// Continuous control (default, as in the paper): the controller is evaluated at every RK4
// stage with exact measurements. Sampled control: the controller runs at a fixed rate with
// zero-order hold, optionally with Gaussian noise on lengths and pose and encoder quantisation
// of lengths (velocities are measured without noise).
#pragma once

#include "cdpr/sim/result.hpp"
#include "cdpr/sim/scenario.hpp"

namespace cdpr {

/// Runs one closed-loop simulation: Simulator(scenario).run() (cdpr/sim/simulator.hpp), to the
/// end. Throws only on an invalid scenario (before the loop).
SimResult simulate(const Scenario& scenario);

}  // namespace cdpr
