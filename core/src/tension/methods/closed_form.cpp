// Built-in tension-distribution method "closed_form" (docs/MODEL.md §Tension distribution): Pott
// 2009, t = t_m + W^+ (F - W t_m) about the mid tension t_m = (lo + hi) / 2 per cable.
#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr {
namespace {

TdResult closed_form(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t) {
  TdResult res;
  double tol = 0.0;
  detail::WFactor f;
  if (!detail::td_prepare_min_norm(W, F, b, t, res, tol, f)) return res;
  const VecM t_mid = 0.5 * (b.lo + b.hi);
  VecM tp;
  detail::min_norm_solution(f, F - W * t_mid, tp);
  t = t_mid + tp;
  res.status = detail::max_violation(t, b) <= tol ? TdStatus::Feasible : TdStatus::Infeasible;
  res.iterations = 1;
  detail::td_finish(W, F, b, t, res);
  return res;
}

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "closed_form";
  e.description = "Pott 2009 closed form about the mid tension (t_min + t_max) / 2";
  e.rank = 2;
  e.realtime = true;
  e.solve = &cdpr::closed_form;
  registry.add(e);
}
