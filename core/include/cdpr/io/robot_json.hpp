// The robot file (studies/robots/*.json): reading, validation and writing.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "cdpr/io/json_view.hpp"
#include "cdpr/model/robot_model.hpp"

namespace cdpr {

/// Loads and validates a robot JSON file (see robots/kntu_cdrpm.json for the schema).
RobotModel load_robot(const std::string& path);
/// Same from an already-parsed document; `source` names it in error messages.
RobotModel robot_from_json(const nlohmann::json& j, const std::string& source);
nlohmann::json robot_to_json(const RobotModel& robot);

/// Reads the optional drive fields of `v` (a robot file's root, or a scenario's plant, which
/// overrides the robot's) into `e` and `w`, keeping what is absent: cable_EA_N,
/// cable_damping_N_s and winch {inertia_kg_m2, gear_ratio, drum_radius_m, viscous_N_m_s,
/// coulomb_N_m, torque_limit_N_m}. Throws ConfigError naming the file and field on a bad value.
void read_drive_fields(const JsonView& v, CableElasticity& e, WinchParams& w);

}  // namespace cdpr
