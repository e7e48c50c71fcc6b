// Built-in tension-distribution method "reference" (docs/MODEL.md §Tension distribution): Ceres
// bounded least squares (tension_reference.cpp). It allocates, so it is for checks only.
#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr {
namespace {

TdResult reference(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t) {
  TdResult res;
  double tol = 0.0;
  if (!detail::td_check_inputs(W, F, b, t, res, tol)) return res;
  res = detail::reference_solve(W, F, b, t);
  detail::td_finish(W, F, b, t, res);
  return res;
}

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "reference";
  e.description = "Ceres bounded least squares (allocates): the independent check";
  e.rank = 6;
  e.realtime = false;
  e.solve = &cdpr::reference;
  registry.add(e);
}
