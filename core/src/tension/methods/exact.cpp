// Built-in tension-distribution method "exact" (docs/MODEL.md §Tension distribution): the
// minimum |t|_2 within the bounds. t0 = W^+ F is orthogonal to null(W) and N orthonormal, so
// |t0 + N lambda|^2 = |t0|^2 + |lambda|^2: the answer is the feasible lambda nearest the origin,
// on the 2-D null-space polygon for m = 8 (tension_polygon.cpp), by the active set otherwise.
#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr::detail {

TdResult min_norm_tensions(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t,
                           TdWorkspace* ws, bool polygon) {
  TdResult res;
  double tol = 0.0;
  WFactor f_local;
  WFactor& f = ws != nullptr ? ws->f : f_local;
  VecM t0;
  if (!td_prepare(W, F, b, t, res, tol, f, t0, ws)) return res;
  res.status = nearest_feasible(f, b, tol, t0, t, res.iterations,
                                ws != nullptr && polygon ? ws->active : nullptr, true, polygon);
  td_finish(W, F, b, t, res);
  return res;
}

}  // namespace cdpr::detail

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "exact";
  e.description = "exact min |t|_2 on the 2-D null-space polygon (m = 8; else active set)";
  e.rank = 4;
  e.realtime = true;
  e.solve = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
               cdpr::VecM& t) { return cdpr::detail::min_norm_tensions(W, F, b, t, nullptr); };
  e.solve_ws = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
                  cdpr::VecM& t, cdpr::TdWorkspace& ws) {
    return cdpr::detail::min_norm_tensions(W, F, b, t, &ws);
  };
  registry.add(e);
}
