// Built-in tension-distribution method "improved_closed_form" (docs/MODEL.md §Tension
// distribution): Pott 2013, the closed form about the mid tension with the worst violated cable
// fixed at its bound and the closed form applied again to the others.
#include <algorithm>

#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr {
namespace {

// t_i + (F - W t) spread by W^+: the closed form of Pott 2009 on the cables in `free_idx`, with
// the others fixed at t[i]. Returns false if W restricted to the free cables is rank-deficient.
bool closed_form_on(const Mat6M& W, const Vec6& F, const VecM& t_mid, const int* free_idx,
                    int nfree, VecM& t) {
  Mat6M Wf(6, nfree);
  VecM tf(nfree);
  for (int k = 0; k < nfree; ++k) {
    Wf.col(k) = W.col(free_idx[k]);
    t[free_idx[k]] = t_mid[free_idx[k]];
  }
  const Vec6 rhs = F - W * t;  // t holds t_mid on the free cables, the fixed bounds elsewhere
  detail::WFactor f;
  if (!detail::factor_w(Wf, f, false)) return false;
  detail::min_norm_solution(f, rhs, tf);
  for (int k = 0; k < nfree; ++k) t[free_idx[k]] += tf[k];
  return true;
}

TdStatus improved_closed_form(const Mat6M& W, const Vec6& F, const TensionBounds& b, double tol,
                              VecM& t, int& iterations) {
  const int m = static_cast<int>(W.cols());
  const VecM t_mid = 0.5 * (b.lo + b.hi);
  int free_idx[kMaxCables];
  int nfree = m;
  for (int i = 0; i < m; ++i) free_idx[i] = i;
  t = t_mid;
  iterations = 0;
  while (true) {
    ++iterations;
    if (!closed_form_on(W, F, t_mid, free_idx, nfree, t)) return TdStatus::Infeasible;
    // Pott 2013: the free cable that violates its bound most is fixed at that bound and the
    // closed form is applied again to the others, as long as they still span the wrench space.
    int worst = -1;
    double worst_v = tol;
    for (int k = 0; k < nfree; ++k) {
      const int i = free_idx[k];
      const double v = std::max(b.lo[i] - t[i], t[i] - b.hi[i]);
      if (v > worst_v) {
        worst_v = v;
        worst = k;
      }
    }
    if (worst < 0) return TdStatus::Feasible;
    if (nfree <= 6) return TdStatus::Infeasible;  // no redundancy left to shift tension with
    const int i = free_idx[worst];
    t[i] = t[i] < b.lo[i] ? b.lo[i] : b.hi[i];
    for (int k = worst; k + 1 < nfree; ++k) free_idx[k] = free_idx[k + 1];
    --nfree;
  }
}

TdResult improved(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t) {
  TdResult res;
  double tol = 0.0;
  detail::WFactor f;  // only the rank check: the iterations factor their own subsets of W
  if (!detail::td_prepare_min_norm(W, F, b, t, res, tol, f)) return res;
  res.status = improved_closed_form(W, F, b, tol, t, res.iterations);
  detail::td_finish(W, F, b, t, res);
  return res;
}

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::TensionMethodRegistry, registry) {
  cdpr::TensionMethodEntry e;
  e.name = "improved_closed_form";
  e.description = "Pott 2013 improved closed form: fix the worst violated cable, recompute";
  e.rank = 3;
  e.realtime = true;
  e.solve = &cdpr::improved;
  registry.add(e);
}
