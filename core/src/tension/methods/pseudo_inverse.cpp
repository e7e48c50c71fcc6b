// Built-in tension-distribution method "pseudo_inverse" (docs/MODEL.md §Tension distribution).
#include "cdpr/tension/tension_distribution.hpp"

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "pseudo_inverse";
  e.description = "t = W^+ F (paper eq. 15), minimum norm, ignores the bounds";
  e.rank = 1;
  e.realtime = true;
  e.solve = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
               cdpr::VecM& t) {
    return cdpr::distribute_tensions(cdpr::TdMethod::PseudoInverse, W, F, b, t);
  };
  registry.add(e);
}
