// Built-in cable model "weight_only" (docs/MODEL.md §Cable inertia, §Plant).
#include "cdpr/dynamics/dynamics.hpp"

CDPR_REGISTER_BUILTIN(cdpr::CableModelRegistry, registry) {
  cdpr::CableModelEntry e;
  e.name = "weight_only";
  e.description = "massless dynamics plus the cables' weight (a static check)";
  e.rank = 4;
  e.physics.inertia = false;
  e.physics.weight = true;
  registry.add(e);
}
