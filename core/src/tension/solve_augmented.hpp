// Dense solve of the tension solvers' small square systems (core/src/tension/, private).
#pragma once

#include <cmath>
#include <utility>

namespace cdpr::detail {

/// Gaussian elimination with partial pivoting on the n x (n + 1) augmented system held in the
/// leading block of `a` (n < C <= R + 1). False, with `x` unset, when a pivot is not above
/// pivot_tol in magnitude (singular to that tolerance, or not finite).
template <int R, int C>
bool solve_augmented(double (&a)[R][C], int n, double* x, double pivot_tol) {
  static_assert(C >= 2 && R >= C - 1, "an augmented system has one more column than rows");
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r)
      if (std::abs(a[r][c]) > std::abs(a[p][c])) p = r;
    if (!(std::abs(a[p][c]) > pivot_tol)) return false;
    if (p != c)
      for (int k = 0; k <= n; ++k) std::swap(a[p][k], a[c][k]);
    for (int r = c + 1; r < n; ++r) {
      const double f = a[r][c] / a[c][c];
      for (int k = c; k <= n; ++k) a[r][k] -= f * a[c][k];
    }
  }
  for (int c = n - 1; c >= 0; --c) {
    double s = a[c][n];
    for (int k = c + 1; k < n; ++k) s -= a[c][k] * x[k];
    x[c] = s / a[c][c];
  }
  return true;
}

}  // namespace cdpr::detail
