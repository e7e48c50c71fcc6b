// Built-in cable model "elastic_inertial" (docs/MODEL.md §Elastic cables and winches).
#include "cdpr/dynamics/dynamics.hpp"

CDPR_REGISTER_BUILTIN(cdpr::CableModelRegistry, registry) {
  cdpr::CableModelEntry e;
  e.name = "elastic_inertial";
  e.description = "elastic cables that also carry the inertia of the \"inertial\" model";
  e.rank = 6;
  e.physics.inertia = true;
  e.physics.elastic = true;
  registry.add(e);
}
