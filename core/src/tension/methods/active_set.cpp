// Built-in tension-distribution method "active_set" (docs/MODEL.md §Tension distribution): the
// same minimum |t|_2 problem as "exact", by the Goldfarb-Idnani dual active set in the null
// space for every m >= 7 (tension_active_set.cpp), never the polygon: the exact method's
// detail::min_norm_tensions with polygon = false.
#include "cdpr/tension/tension_distribution.hpp"

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "active_set";
  e.description = "Goldfarb-Idnani dual active set in the null space, any m >= 7";
  e.rank = 5;
  e.realtime = true;
  e.solve = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
               cdpr::VecM& t) {
    return cdpr::detail::min_norm_tensions(W, F, b, t, nullptr, false);
  };
  e.solve_ws = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
                  cdpr::VecM& t, cdpr::TdWorkspace& ws) {
    return cdpr::detail::min_norm_tensions(W, F, b, t, &ws, false);
  };
  registry.add(e);
}
