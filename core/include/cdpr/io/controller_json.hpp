// A ControllerConfig from a scenario's "controller" object. The field names, the choice lists
// and the controller's own options come from the controller and tension-method registries.
#pragma once

#include <string>
#include <vector>

#include "cdpr/control/controller.hpp"
#include "cdpr/io/json_view.hpp"

namespace cdpr {

/// From {"type": "integrated", "Kpw": 1e4 or [6], "Kvw": ..., "Kpj": 2e5, "Kvj": 2e4,
///  "tension_distribution": "exact", "tension_guard": "none"|"null_space_shift",
///  "coriolis_feedforward": false, <the type's own options>}. Fields not listed in
/// `extra_keys` or above are errors.
ControllerConfig controller_config_from_json(const JsonView& v,
                                             const std::vector<std::string>& extra_keys = {});

}  // namespace cdpr
