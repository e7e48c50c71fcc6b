// Built-in tension-distribution method "reference" (docs/MODEL.md §Tension distribution).
#include "cdpr/tension/tension_distribution.hpp"

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "reference";
  e.description = "Ceres bounded least squares (allocates): the independent check";
  e.rank = 6;
  e.realtime = false;
  e.solve = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
               cdpr::VecM& t) {
    return cdpr::distribute_tensions(cdpr::TdMethod::Reference, W, F, b, t);
  };
  registry.add(e);
}
