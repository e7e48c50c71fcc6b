// Built-in tension-distribution method "rate_limited" (docs/MODEL.md §Tension distribution,
// Rate-limited): the exact minimum-|t|_2 distribution with each cable's change from the previous
// call's tensions bounded by delta = TdWorkspace::rate_limit_N (the controller's
// tension_rate_limit_N): per-cable bounds [max(lo_i, t_prev,i - delta), min(hi_i, t_prev,i +
// delta)]. A continuity-preserving distribution in the sense of the literature (bounded change
// per sample); the limit is a constraint of the exact polygon problem, not a filter, so W t = F
// holds exactly. When the intersected set is empty the limit is dropped for that call: the
// unlimited exact answer with status Feasible (Optimal means the limit held). The first call,
// the call after a failure or a reset, and calls without a workspace have no previous tensions
// and return the exact method's answer.
#include <cmath>

#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr {
namespace {

TdResult rate_limited(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t,
                      TdWorkspace& ws) {
  TdResult res;
  double tol = 0.0;
  VecM t0;
  const bool had_prev = ws.has_prev;
  ws.has_prev = false;
  if (!detail::td_prepare(W, F, b, t, res, tol, ws.f, t0, &ws)) return res;
  const double delta = ws.rate_limit_N;
  if (!(delta > 0.0) || !std::isfinite(delta)) {  // the configuration check rejects this first
    res.status = TdStatus::InvalidInput;
    detail::td_finish(W, F, b, t, res);
    return res;
  }
  bool limited = false;
  if (had_prev && ws.t_prev.size() == W.cols()) {
    const TensionBounds lim(b.lo.array().max(ws.t_prev.array() - delta).matrix(),
                            b.hi.array().min(ws.t_prev.array() + delta).matrix());
    // An empty intersection needs no compromise: the unlimited answer replaces it.
    limited = (lim.lo.array() <= lim.hi.array()).all() &&
              detail::nearest_feasible(ws.f, lim, tol, t0, t, res.iterations, ws.active, false) ==
                  TdStatus::Optimal;
  }
  if (limited) {
    res.status = TdStatus::Optimal;
  } else {
    int it = 0;
    res.status = detail::nearest_feasible(ws.f, b, tol, t0, t, it, ws.active);
    res.iterations += it;
    if (had_prev && res.status == TdStatus::Optimal) res.status = TdStatus::Feasible;
    if (had_prev) ++ws.rate_limit_dropped;
  }
  detail::td_finish(W, F, b, t, res);
  ws.has_prev = td_success(res.status);
  if (ws.has_prev) ws.t_prev = t;
  return res;
}

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "rate_limited";
  e.description = "exact min |t|_2 with |t_i - t_prev,i| <= tension_rate_limit_N per call";
  e.rank = 10;
  e.realtime = true;
  e.solve = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
               cdpr::VecM& t) {  // no previous tensions without a workspace
    return cdpr::detail::min_norm_tensions(W, F, b, t, nullptr);
  };
  e.solve_ws = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
                  cdpr::VecM& t,
                  cdpr::TdWorkspace& ws) { return cdpr::rate_limited(W, F, b, t, ws); };
  registry.add(e);
}
