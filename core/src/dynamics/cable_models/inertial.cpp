// Built-in cable model "inertial" (docs/MODEL.md §Cable inertia, §Plant).
#include "cdpr/dynamics/dynamics.hpp"

CDPR_REGISTER_BUILTIN(cdpr::CableModelRegistry, registry) {
  cdpr::CableModelEntry e;
  e.name = "inertial";
  e.description =
      "uniform straight cables of mass rho L: inertial reaction (the paper's eq. 6, made "
      "consistent)";
  e.rank = 2;
  e.physics.inertia = true;
  e.physics.weight = false;
  registry.add(e);
}
