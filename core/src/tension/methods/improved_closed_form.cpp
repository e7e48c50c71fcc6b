// Built-in tension-distribution method "improved_closed_form" (docs/MODEL.md §Tension
// distribution).
#include "cdpr/tension/tension_distribution.hpp"

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "improved_closed_form";
  e.description = "Pott 2013 improved closed form: fix the worst violated cable, recompute";
  e.rank = 3;
  e.realtime = true;
  e.solve = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
               cdpr::VecM& t) {
    return cdpr::distribute_tensions(cdpr::TdMethod::ImprovedClosedForm, W, F, b, t);
  };
  registry.add(e);
}
