// Built-in cable model "elastic" (docs/MODEL.md §Elastic cables and winches).
#include "cdpr/dynamics/dynamics.hpp"

CDPR_REGISTER_BUILTIN(cdpr::CableModelRegistry, registry) {
  cdpr::CableModelEntry e;
  e.name = "elastic";
  e.description =
      "massless straight cables of axial stiffness EA and Kelvin-Voigt damping: the encoders "
      "measure the unstretched length the winch pays out";
  e.rank = 5;
  e.physics.elastic = true;
  registry.add(e);
}
