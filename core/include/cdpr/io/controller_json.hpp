// A ControllerConfig from a scenario's "controller" object. The field names, the choice lists
// and the controller's own options come from the controller and tension-method registries.
#pragma once

#include <string>
#include <vector>

#include "cdpr/control/controller.hpp"
#include "cdpr/io/json_view.hpp"

namespace cdpr {

/// From {"type": "integrated", "Kpw": 1e4 or [6], "Kvw": ..., "tension_distribution": "exact",
///  ..., <the type's own options>}: the common options of controller_options() (absent ones keep
/// their defaults), then the type's own. Fields not listed in `extra_keys` or among these are
/// errors; so is a value out of its option's range ("file: controller.Kpj: expected ...").
ControllerConfig controller_config_from_json(const JsonView& v,
                                             const std::vector<std::string>& extra_keys = {});

}  // namespace cdpr
