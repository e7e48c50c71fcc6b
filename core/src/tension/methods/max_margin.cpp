// Built-in tension-distribution method "max_margin" (docs/MODEL.md §Tension distribution, Maximum
// margin): the tensions of W t = F that maximise the smallest slack to both bounds,
// s* = max min_i min(t_i - lo_i, hi_i - t_i), the centre of the feasible set in the Chebyshev
// sense (tension_slack, the margin of the workspace analysis).
// Exact LP in the null-space coordinates (detail::max_margin_lp). Ties: where several tensions
// attain s*, the one of minimum |t|_2 among them (the exact method on the bounds shrunk by s*).
#include <algorithm>
#include <cmath>

#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr {
namespace {

double min_slack(const VecM& t, const TensionBounds& b) {
  return std::min((t - b.lo).minCoeff(), (b.hi - t).minCoeff());
}

TdResult max_margin(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t,
                    TdWorkspace* ws) {
  TdResult res;
  double tol = 0.0;
  detail::WFactor f_local;
  detail::WFactor& f = ws != nullptr ? ws->f : f_local;
  VecM t0;
  if (!detail::td_prepare(W, F, b, t, res, tol, f, t0, ws)) return res;
  const int r = f.r;
  t = t0;
  if (r == 0) {
    res.status = min_slack(t, b) >= -tol ? TdStatus::Optimal : TdStatus::Infeasible;
  } else {
    Vec6 lam;
    bool unique = false;
    const double s = detail::max_margin_lp(t0, f.N, r, b, lam, unique, res.iterations);
    t.noalias() += f.N.leftCols(r) * lam.head(r);
    // Infeasible: lam maximises a negative slack, i.e. the least possible max bound violation.
    res.status = s >= -tol ? TdStatus::Optimal : TdStatus::Infeasible;
    if (res.status == TdStatus::Optimal && !unique && s > 0.0) {
      // The maximisers are the set {lo + s* <= t <= hi - s*}: its minimum-norm point. The bounds
      // are shrunk by s* less a relative 1e-9, so that rounding cannot empty the set.
      const double margin = std::max(tol, 1e-9 * s);
      TensionBounds shrunk(b.lo.array() + (s - margin), b.hi.array() - (s - margin));
      VecM tt;
      int it = 0;
      if (detail::nearest_feasible(f, shrunk, tol, t0, tt, it, nullptr) == TdStatus::Optimal &&
          min_slack(tt, b) >= s - 2.0 * margin)
        t = tt;
      res.iterations += it;
    }
  }
  detail::td_finish(W, F, b, t, res);
  return res;
}

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "max_margin";
  e.description = "maximise the smallest slack to both bounds (exact LP; ties: min |t|_2)";
  e.rank = 7;
  e.realtime = true;
  e.solve = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
               cdpr::VecM& t) { return cdpr::max_margin(W, F, b, t, nullptr); };
  e.solve_ws = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
                  cdpr::VecM& t,
                  cdpr::TdWorkspace& ws) { return cdpr::max_margin(W, F, b, t, &ws); };
  registry.add(e);
}
