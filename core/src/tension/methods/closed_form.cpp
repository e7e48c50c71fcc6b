// Built-in tension-distribution method "closed_form" (docs/MODEL.md §Tension distribution).
#include "cdpr/tension/tension_distribution.hpp"

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "closed_form";
  e.description = "Pott 2009 closed form about the mid tension (t_min + t_max) / 2";
  e.rank = 2;
  e.realtime = true;
  e.solve = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
               cdpr::VecM& t) {
    return cdpr::distribute_tensions(cdpr::TdMethod::ClosedForm, W, F, b, t);
  };
  registry.add(e);
}
