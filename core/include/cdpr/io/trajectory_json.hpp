// A trajectory from a scenario's "trajectory" object: {"type": <trajectory registry name>,
// <its options>}. Unknown fields and bad values throw ConfigError naming the file and field.
#pragma once

#include <memory>
#include <string>

#include "cdpr/io/json_view.hpp"
#include "cdpr/trajectory/trajectory.hpp"

namespace cdpr {

/// Paths that are not absolute are relative to `base_dir`.
std::unique_ptr<Trajectory> trajectory_from_json(const JsonView& v, const std::string& base_dir);

}  // namespace cdpr
