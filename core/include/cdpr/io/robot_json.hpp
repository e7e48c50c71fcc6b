// The robot file (studies/robots/*.json): reading, validation and writing.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "cdpr/model/robot_model.hpp"

namespace cdpr {

/// Loads and validates a robot JSON file (see robots/kntu_cdrpm.json for the schema).
RobotModel load_robot(const std::string& path);
/// Same from an already-parsed document; `source` names it in error messages.
RobotModel robot_from_json(const nlohmann::json& j, const std::string& source);
nlohmann::json robot_to_json(const RobotModel& robot);

}  // namespace cdpr
