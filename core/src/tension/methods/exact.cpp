// Built-in tension-distribution method "exact" (docs/MODEL.md §Tension distribution).
#include "cdpr/tension/tension_distribution.hpp"

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "exact";
  e.description = "exact min |t|_2 on the 2-D null-space polygon (m = 8; else active set)";
  e.rank = 4;
  e.realtime = true;
  e.solve = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
               cdpr::VecM& t) {
    return cdpr::distribute_tensions(cdpr::TdMethod::ExactPolygon, W, F, b, t);
  };
  e.solve_ws = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
                  cdpr::VecM& t, cdpr::TdWorkspace& ws) {
    return cdpr::distribute_tensions(cdpr::TdMethod::ExactPolygon, W, F, b, t, ws);
  };
  registry.add(e);
}
