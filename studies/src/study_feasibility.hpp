// Whether a robot holds its platform still at the home pose (p = 0, R = I) under gravity: the
// exact tension distribution of the gravity wrench within every cable's own bounds. `cdpr robot`
// prints it; a study whose runs start at home refuses a robot that cannot (docs/ROBOTS.md).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cdpr/io/json_view.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/sim/scenario.hpp"
#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr::study {

struct HomeHold {
  bool feasible = false;
  TdResult td;
  VecM tensions_N;  ///< the distribution's tensions (meaningful when feasible)
};

/// Exact (polygon) distribution of G(I) with W at the home pose.
HomeHold hold_at_home(const RobotModel& robot);

/// Throws ConfigError when the run `sc` starts at the home pose (its reference at t = 0 is
/// p = 0, R = I, to 1e-12) and its plant robot cannot hold the platform there. The message
/// names the robot file (the scenario's "robot" field, relative paths under `base_dir` as the
/// loader reads them), the home pose and `where` (the spec and run).
void require_feasible_home(const Scenario& sc, const nlohmann::json& scenario,
                           const std::string& base_dir, const std::string& where);

/// Values for a "workspace_samples" axis: {"count": N, "seed": S, "wrench_box": [6] (default
/// 0), "orientation_rad": [3] (default 0)}: N seeded positions from the feasible workspace of the
/// base scenario's robot, each a JSON [x, y, z].
std::vector<nlohmann::json> workspace_sample_values(const JsonView& v, const std::string& base_dir,
                                                    const nlohmann::json& base_scenario);

}  // namespace cdpr::study
