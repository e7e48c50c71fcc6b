// Built-in tension-distribution method "pseudo_inverse" (docs/MODEL.md §Tension distribution):
// t = W^+ F (paper eq. 15), the minimum-norm solution, whatever the bounds.
#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr {
namespace {

TdResult pseudo_inverse(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t) {
  TdResult res;
  double tol = 0.0;
  detail::WFactor f;
  if (!detail::td_prepare_min_norm(W, F, b, t, res, tol, f)) return res;
  detail::min_norm_solution(f, F, t);
  // The unconstrained minimum-norm solution is the constrained optimum when it is feasible.
  res.status = detail::max_violation(t, b) <= tol ? TdStatus::Optimal : TdStatus::Infeasible;
  res.iterations = 1;
  detail::td_finish(W, F, b, t, res);
  return res;
}

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "pseudo_inverse";
  e.description = "t = W^+ F (paper eq. 15), minimum norm, ignores the bounds";
  e.rank = 1;
  e.realtime = true;
  e.solve = &cdpr::pseudo_inverse;
  registry.add(e);
}
