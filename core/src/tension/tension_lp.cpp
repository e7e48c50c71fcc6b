// Small dense linear programs in the null-space coordinates: the exact LP solver behind the
// max-margin and minimum infinity-norm distributions (docs/MODEL.md §Tension distribution).
//
// small_lp_max is the primal active-set form of the simplex method (Fletcher, "Practical Methods
// of Optimization", 2nd ed., 1987, ch. 8) for max c . x s.t. A x <= b with free variables: from a
// feasible x with a working set of tight, linearly independent rows, it moves along the
// projection of c onto the null space of the working rows until a new row blocks (ratio test),
// and at a point where c lies in their span it drops a row with a negative multiplier. Bland's
// rule (lowest index to leave, lowest index among tied blockers to enter) rules out cycling, so
// it stops after finitely many pivots at an exact vertex (re-solved from its tight rows at the
// end) or, for a tied optimum, at a point of the optimal face. Everything is on the stack.
#include <algorithm>
#include <cmath>
#include <limits>

#include "cdpr/tension/tension_distribution.hpp"
#include "solve_augmented.hpp"

namespace cdpr::detail {
namespace {

constexpr int kLpMaxIterations = 200;

// NV > 0 fixes the number of variables at compile time (the loops unroll); NV = 0 reads lp.n.
template <int NV>
LpOutcome small_lp_impl(const SmallLp& lp, double* x, bool& unique, int& iterations) {
  const int n = NV > 0 ? NV : lp.n, K = lp.K;
  unique = false;
  iterations = 0;
  int ws[kLpMaxVars];  // working set: row indices, in the order added
  int k = 0;
  bool in_ws[kLpMaxRows] = {};
  double cn2 = 0.0;
  for (int j = 0; j < n; ++j) cn2 += lp.c[j] * lp.c[j];
  constexpr double kEps = 1e-12;
  double rnorm2[kLpMaxRows];  // squared row norms, for the scale-free blocking test
  for (int r = 0; r < K; ++r) {
    double a2 = 0.0;
    for (int j = 0; j < n; ++j) a2 += lp.A[r][j] * lp.A[r][j];
    rnorm2[r] = a2;
  }
  while (iterations < kLpMaxIterations) {
    ++iterations;
    // Orthonormal basis q of the working rows (modified Gram-Schmidt) and the lower-triangular
    // L with a_ws[i] = sum_l L[i][l] q[l].
    double q[kLpMaxVars][kLpMaxVars], L[kLpMaxVars][kLpMaxVars];
    for (int i = 0; i < k; ++i) {
      const double* a = lp.A[ws[i]];
      for (int j = 0; j < n; ++j) q[i][j] = a[j];
      for (int l = 0; l < i; ++l) {
        double d = 0.0;
        for (int j = 0; j < n; ++j) d += q[l][j] * q[i][j];
        L[i][l] = d;
        for (int j = 0; j < n; ++j) q[i][j] -= d * q[l][j];
      }
      double nn = 0.0;
      for (int j = 0; j < n; ++j) nn += q[i][j] * q[i][j];
      nn = std::sqrt(nn);
      L[i][i] = nn;
      for (int j = 0; j < n; ++j) q[i][j] /= nn;
    }
    // Direction: c projected onto the null space of the working rows.
    double d[kLpMaxVars], g[kLpMaxVars];
    for (int j = 0; j < n; ++j) d[j] = lp.c[j];
    for (int l = 0; l < k; ++l) {
      double s = 0.0;
      for (int j = 0; j < n; ++j) s += q[l][j] * lp.c[j];
      g[l] = s;
      for (int j = 0; j < n; ++j) d[j] -= s * q[l][j];
    }
    double dn2 = 0.0;
    for (int j = 0; j < n; ++j) dn2 += d[j] * d[j];
    if (k < n && dn2 > kEps * kEps * cn2) {
      // Ratio test: the first row the step x + alpha d reaches (lowest index among ties).
      double best = std::numeric_limits<double>::infinity();
      int enter = -1;
      const double eps2_dn2 = kEps * kEps * dn2;
      for (int r = 0; r < K; ++r) {
        if (in_ws[r]) continue;
        const double* a = lp.A[r];
        double ad = 0.0, ax = 0.0;
        for (int j = 0; j < n; ++j) {
          ad += a[j] * d[j];
          ax += a[j] * x[j];
        }
        // ad > kEps |d| |a_r|, squared (no square root in the loop).
        if (!(ad > 0.0) || !(ad * ad > eps2_dn2 * rnorm2[r])) continue;
        const double alpha = std::max(0.0, lp.b[r] - ax) / ad;
        if (alpha < best) {
          best = alpha;
          enter = r;
        }
      }
      if (enter < 0) return LpOutcome::Unbounded;
      for (int j = 0; j < n; ++j) x[j] += best * d[j];
      ws[k++] = enter;
      in_ws[enter] = true;
      continue;
    }
    // c is in the span of the working rows: multipliers y from L^T y = g (c = A_ws^T y).
    double y[kLpMaxVars];
    for (int i = k - 1; i >= 0; --i) {
      double s = g[i];
      for (int l = i + 1; l < k; ++l) s -= L[l][i] * y[l];
      y[i] = s / L[i][i];
    }
    int leave = -1;
    double ymin = std::numeric_limits<double>::infinity();
    for (int i = 0; i < k; ++i) {
      ymin = std::min(ymin, y[i]);
      if (y[i] < -kEps * std::sqrt(cn2) && (leave < 0 || ws[i] < ws[leave])) leave = i;
    }
    if (leave < 0) {
      unique = k == n && ymin > 1e-9 * std::sqrt(cn2);
      if (k == n) {  // the vertex, solved from its tight rows (removes the steps' rounding)
        double a[kLpMaxVars][kLpMaxVars + 1], xv[kLpMaxVars];
        for (int i = 0; i < n; ++i) {
          for (int j = 0; j < n; ++j) a[i][j] = lp.A[ws[i]][j];
          a[i][n] = lp.b[ws[i]];
        }
        if (solve_augmented(a, n, xv, 1e-14))
          for (int j = 0; j < n; ++j) x[j] = xv[j];
      }
      return LpOutcome::Optimal;
    }
    in_ws[ws[leave]] = false;
    for (int i = leave; i + 1 < k; ++i) ws[i] = ws[i + 1];
    --k;
  }
  return LpOutcome::IterationLimit;
}

}  // namespace

LpOutcome small_lp_max(const SmallLp& lp, double* x, bool& unique, int& iterations) {
  switch (lp.n) {
    case 2:
      return small_lp_impl<2>(lp, x, unique, iterations);
    case 3:
      return small_lp_impl<3>(lp, x, unique, iterations);
    case 4:
      return small_lp_impl<4>(lp, x, unique, iterations);
    default:
      return small_lp_impl<0>(lp, x, unique, iterations);
  }
}

double max_margin_lp(const VecM& base, const MatMM& N, int r, const TensionBounds& bounds,
                     Vec6& lambda, bool& unique, int& iterations) {
  // Variables (lambda, s): max s s.t. s - n_i . lambda <= base_i - lo_i and
  // s + n_i . lambda <= hi_i - base_i. s is bounded above (the two rows of a cable sum to
  // 2 s <= hi_i - lo_i), and any lambda with s = its smallest slack is feasible. The start is
  // the projection of the mid-range (lo + hi) / 2, usually a few pivots from the optimum.
  const int m = static_cast<int>(base.size());
  lambda.setZero();
  unique = false;
  iterations = 0;
  if (r < 1 || r + 1 > kLpMaxVars || m < r) return -std::numeric_limits<double>::infinity();
  SmallLp lp;
  lp.n = r + 1;
  lp.K = 2 * m;
  double x[kLpMaxVars] = {};
  for (int i = 0; i < m; ++i) {
    const double d = 0.5 * (bounds.lo[i] + bounds.hi[i]) - base[i];
    for (int j = 0; j < r; ++j) x[j] += N(i, j) * d;
  }
  double s0 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < m; ++i) {
    double ti = base[i];
    for (int j = 0; j < r; ++j) ti += N(i, j) * x[j];
    double* lo_row = lp.A[2 * i];
    double* hi_row = lp.A[2 * i + 1];
    for (int j = 0; j < r; ++j) {
      lo_row[j] = -N(i, j);
      hi_row[j] = N(i, j);
    }
    lo_row[r] = hi_row[r] = 1.0;
    lp.b[2 * i] = base[i] - bounds.lo[i];
    lp.b[2 * i + 1] = bounds.hi[i] - base[i];
    s0 = std::min({s0, ti - bounds.lo[i], bounds.hi[i] - ti});
  }
  for (int j = 0; j < r; ++j) lp.c[j] = 0.0;
  lp.c[r] = 1.0;
  x[r] = s0;
  small_lp_max(lp, x, unique, iterations);  // s is bounded, so never Unbounded
  for (int j = 0; j < r; ++j) lambda[j] = x[j];
  // The true smallest slack at the returned lambda (never better than the LP's own claim).
  double s = std::numeric_limits<double>::infinity();
  for (int i = 0; i < m; ++i) {
    double ti = base[i];
    for (int j = 0; j < r; ++j) ti += N(i, j) * lambda[j];
    s = std::min({s, ti - bounds.lo[i], bounds.hi[i] - ti});
  }
  return s;
}

}  // namespace cdpr::detail
