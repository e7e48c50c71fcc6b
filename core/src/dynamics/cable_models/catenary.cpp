// Built-in cable model "catenary" (docs/MODEL.md §Elastic catenary, §Elastic cables and winches).
#include "cdpr/dynamics/dynamics.hpp"

CDPR_REGISTER_BUILTIN(cdpr::CableModelRegistry, registry) {
  cdpr::CableModelEntry e;
  e.name = "catenary";
  e.description =
      "elastic cables that sag under their own weight (Irvine's elastic catenary, quasi-static): "
      "the platform feels the catenary's end force";
  e.rank = 7;
  e.physics.elastic = true;
  e.physics.sag = true;
  registry.add(e);
}
