// Built-in cable model "inertial_with_weight" (docs/MODEL.md §Cable inertia, §Plant).
#include "cdpr/dynamics/dynamics.hpp"

CDPR_REGISTER_BUILTIN(cdpr::CableModelRegistry, registry) {
  cdpr::CableModelEntry e;
  e.name = "inertial_with_weight";
  e.description = "inertial cables plus their own weight";
  e.rank = 3;
  e.physics.inertia = true;
  e.physics.weight = true;
  registry.add(e);
}
