// Built-in tension-distribution method "min_inf_norm" (docs/MODEL.md §Tension distribution,
// Minimum infinity-norm): the tensions of W t = F within the bounds that minimise the largest
// tension max_i t_i (tensions are >= 0, so this is the infinity norm). Exact: an LP in (lambda, z),
// t = W^+ F + N lambda, t_i <= z, solved by detail::small_lp_max from the max-margin point (which
// also decides feasibility). Ties: the minimum-|t|_2 point among the minimisers (the exact method
// with the upper bounds lowered to z*).
#include <algorithm>
#include <cmath>

#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr {
namespace {

TdResult min_inf_norm(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t,
                      TdWorkspace* ws) {
  TdResult res;
  double tol = 0.0;
  detail::WFactor f_local;
  detail::WFactor& f = ws != nullptr ? ws->f : f_local;
  VecM t0;
  if (!detail::td_prepare(W, F, b, t, res, tol, f, t0, ws)) return res;
  const int r = f.r, m = static_cast<int>(W.cols());
  t = t0;
  if (r == 0) {
    const double v = std::max((b.lo - t).maxCoeff(), (t - b.hi).maxCoeff());
    res.status = v <= tol ? TdStatus::Optimal : TdStatus::Infeasible;
    detail::td_finish(W, F, b, t, res);
    return res;
  }
  Vec6 lam;
  bool unique = false;
  const double s = detail::max_margin_lp(t0, f.N, r, b, lam, unique, res.iterations);
  t.noalias() += f.N.leftCols(r) * lam.head(r);
  if (s < -tol) {  // empty: the max-margin point is the compromise of least max violation
    res.status = TdStatus::Infeasible;
    detail::td_finish(W, F, b, t, res);
    return res;
  }
  // max -z s.t. n_i . lambda - z <= -t0_i, and the strips (widened by tol: the start point may
  // sit that far outside them).
  detail::SmallLp lp;
  lp.n = r + 1;
  lp.K = 3 * m;
  for (int i = 0; i < m; ++i) {
    double* up = lp.A[3 * i];
    double* lo = lp.A[3 * i + 1];
    double* hi = lp.A[3 * i + 2];
    for (int j = 0; j < r; ++j) {
      up[j] = hi[j] = f.N(i, j);
      lo[j] = -f.N(i, j);
    }
    up[r] = -1.0;
    lo[r] = hi[r] = 0.0;
    lp.b[3 * i] = -t0[i];
    lp.b[3 * i + 1] = t0[i] - b.lo[i] + tol;
    lp.b[3 * i + 2] = b.hi[i] - t0[i] + tol;
  }
  for (int j = 0; j < r; ++j) lp.c[j] = 0.0;
  lp.c[r] = -1.0;
  double x[detail::kLpMaxVars] = {};
  for (int j = 0; j < r; ++j) x[j] = lam[j];
  x[r] = t.maxCoeff();
  int it = 0;
  const detail::LpOutcome out = detail::small_lp_max(lp, x, unique, it);
  res.iterations += it;
  if (out != detail::LpOutcome::Optimal) {  // the max-margin point stays: feasible, not minimal
    res.status = TdStatus::NotConverged;
    detail::td_finish(W, F, b, t, res);
    return res;
  }
  VecM tl = t0;
  for (int j = 0; j < r; ++j) tl.noalias() += f.N.col(j) * x[j];
  const double z = tl.maxCoeff();
  t = tl;
  res.status = TdStatus::Optimal;
  if (!unique) {
    const double margin = std::max(tol, 1e-9 * std::max(1.0, std::abs(z)));
    TensionBounds capped(b.lo, b.hi.cwiseMin(z + margin));
    capped.lo = capped.lo.cwiseMin(capped.hi);
    VecM tt;
    int it2 = 0;
    if (detail::nearest_feasible(f, capped, tol, t0, tt, it2, nullptr) == TdStatus::Optimal &&
        tt.maxCoeff() <= z + 2.0 * margin)
      t = tt;
    res.iterations += it2;
  }
  detail::td_finish(W, F, b, t, res);
  return res;
}

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "min_inf_norm";
  e.description = "minimise the largest tension max_i t_i (exact LP; ties: min |t|_2)";
  e.rank = 8;
  e.realtime = true;
  e.solve = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
               cdpr::VecM& t) { return cdpr::min_inf_norm(W, F, b, t, nullptr); };
  e.solve_ws = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
                  cdpr::VecM& t,
                  cdpr::TdWorkspace& ws) { return cdpr::min_inf_norm(W, F, b, t, &ws); };
  registry.add(e);
}
