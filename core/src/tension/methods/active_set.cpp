// Built-in tension-distribution method "active_set" (docs/MODEL.md §Tension distribution).
#include "cdpr/tension/tension_distribution.hpp"

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "active_set";
  e.description = "Goldfarb-Idnani dual active set in the null space, any m >= 7";
  e.rank = 5;
  e.realtime = true;
  e.solve = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
               cdpr::VecM& t) {
    return cdpr::distribute_tensions(cdpr::TdMethod::ActiveSetQP, W, F, b, t);
  };
  e.solve_ws = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
                  cdpr::VecM& t, cdpr::TdWorkspace& ws) {
    return cdpr::distribute_tensions(cdpr::TdMethod::ActiveSetQP, W, F, b, t, ws);
  };
  registry.add(e);
}
