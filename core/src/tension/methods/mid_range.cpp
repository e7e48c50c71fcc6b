// Built-in tension-distribution method "mid_range" (docs/MODEL.md §Tension distribution, Nearest
// to the mid-range): the tensions of W t = F within the bounds nearest the reference
// t_ref = (lo + hi) / 2, min sum_i (t_i - t_ref,i)^2 (unit weights). This is Pott's closed form
// (2009) made exact: the closed form is the unconstrained answer, and where it leaves the bounds
// this method still returns the constrained optimum. With N orthonormal,
// t = base + N mu, base = W^+ F + N N^T t_ref (the projection of t_ref onto W t = F), gives
// |t - t_ref|^2 = |base - t_ref|^2 + |mu|^2: the exact polygon problem with a shifted base.
#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr {
namespace {

TdResult mid_range(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t,
                   TdWorkspace* ws) {
  TdResult res;
  double tol = 0.0;
  detail::WFactor f_local;
  detail::WFactor& f = ws != nullptr ? ws->f : f_local;
  VecM t0;
  if (!detail::td_prepare(W, F, b, t, res, tol, f, t0, ws)) return res;
  const int r = f.r;
  const VecM t_ref = 0.5 * (b.lo + b.hi);
  VecM base = t0;
  if (r > 0) base.noalias() += f.N.leftCols(r) * (f.N.leftCols(r).transpose() * (t_ref - t0));
  res.status = detail::nearest_feasible(f, b, tol, base, t, res.iterations,
                                        ws != nullptr ? ws->active : nullptr);
  detail::td_finish(W, F, b, t, res);
  return res;
}

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "mid_range";
  e.description = "exact min |t - (t_min + t_max) / 2|_2 (the closed form kept in the bounds)";
  e.rank = 9;
  e.realtime = true;
  e.solve = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
               cdpr::VecM& t) { return cdpr::mid_range(W, F, b, t, nullptr); };
  e.solve_ws = [](const cdpr::Mat6M& W, const cdpr::Vec6& F, const cdpr::TensionBounds& b,
                  cdpr::VecM& t,
                  cdpr::TdWorkspace& ws) { return cdpr::mid_range(W, F, b, t, &ws); };
  registry.add(e);
}
