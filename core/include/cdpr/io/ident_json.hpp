// The estimates files of identification (cdpr/ident/identification.hpp) in JSON: a fit's result
// as `cdpr identify` writes it, and a robot with such estimates substituted. It also provides the
// scenario reader's "identified" step (IdentifiedParamsReader, cdpr/io/scenario_json.hpp), so
// that reading a scenario does not depend on the identification code.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "cdpr/ident/identification.hpp"
#include "cdpr/model/robot_model.hpp"

namespace cdpr {

/// JSON of a result: {"kind", "success", "failure_reason", "solver_log", "estimates": {name:
/// {"value", "sigma", "identifiable"}}, "identifiability", "residuals", ..., "model": {mass_kg,
/// com_platform_m, inertia_kg_m2, cable_density_kg_per_m, frame_anchors_m, platform_anchors_m}}.
nlohmann::json result_to_json(const IdResult& r, const std::string& kind);

/// `base` with the fields of an estimates file's "model" object substituted (the form written
/// by result_to_json / `cdpr identify`; also a {"dynamics": {...}, "kinematics": {...}} pair).
/// Throws ConfigError "<source>: model.<field>: ..." on bad content, and "<source>: success:
/// ..." (or dynamics.success / kinematics.success) when the estimates are marked unsuccessful.
RobotParams apply_identified(const RobotParams& base, const nlohmann::json& estimates,
                             const std::string& source);

}  // namespace cdpr
