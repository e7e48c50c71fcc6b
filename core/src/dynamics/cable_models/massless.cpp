// Built-in cable model "massless" (docs/MODEL.md §Cable inertia, §Plant).
#include "cdpr/dynamics/dynamics.hpp"

CDPR_REGISTER_BUILTIN(cdpr::CableModelRegistry, registry) {
  cdpr::CableModelEntry e;
  e.name = "massless";
  e.description = "straight massless cables: the platform sees -t s";
  e.rank = 1;
  e.physics.inertia = false;
  e.physics.weight = false;
  registry.add(e);
}
