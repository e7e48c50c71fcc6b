// Dense dual active-set QP (Goldfarb and Idnani, Math. Programming 27, 1983) for
//   min 1/2 |lambda|^2  s.t.  lo <= base + N lambda <= hi,   lambda in R^r, r = m - 6,
// i.e. the tension distribution after the equality W t = F has been eliminated through the
// null space (see tension_polygon.cpp for why the objective is |lambda|^2).
//
// Why the dual method: it starts from the unconstrained optimum lambda = 0 (no phase 1), adds
// the most violated constraint at each step while keeping the current point optimal for the
// active set, and proves infeasibility when a violated constraint is a nonnegative combination
// of the active ones. With the identity Hessian, the G-I matrices reduce to the Gram matrix of
// the active normals (at most r x r, r <= 6), refactored by Cholesky at every step: cheap at
// this size and free of update drift. After each addition the iterate is recomputed as the
// minimum-norm point of the active constraints, so at termination it is exact up to rounding.
#include <algorithm>
#include <cmath>
#include <limits>

#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr::detail {
namespace {

struct Constraints {
  int m = 0, r = 0;
  const MatMM* N = nullptr;
  double b[2 * kMaxCables];  // a_k . lambda >= b_k, a_{2i} = n_i, a_{2i+1} = -n_i
  bool skip[kMaxCables];

  double a_dot(int k, const double* v) const {
    const int i = k / 2;
    double s = 0.0;
    for (int j = 0; j < r; ++j) s += (*N)(i, j) * v[j];
    return k % 2 == 0 ? s : -s;
  }
  double a_dot_a(int k, int l) const {
    const int i = k / 2, h = l / 2;
    double s = 0.0;
    for (int j = 0; j < r; ++j) s += (*N)(i, j) * (*N)(h, j);
    return (k % 2 == l % 2) ? s : -s;
  }
  void add_a(int k, double c, double* v) const {  // v += c a_k
    const int i = k / 2;
    const double cs = k % 2 == 0 ? c : -c;
    for (int j = 0; j < r; ++j) v[j] += cs * (*N)(i, j);
  }
};

// Solves Gram(act) y = rhs by Cholesky; false if the active normals are (nearly) dependent.
bool solve_gram(const Constraints& c, const int* act, int q, const double* rhs, double* y) {
  double L[6][6];
  for (int i = 0; i < q; ++i) {
    for (int j = 0; j <= i; ++j) {
      double s = c.a_dot_a(act[i], act[j]);
      for (int k = 0; k < j; ++k) s -= L[i][k] * L[j][k];
      if (i == j) {
        if (s <= 1e-14) return false;
        L[i][i] = std::sqrt(s);
      } else {
        L[i][j] = s / L[j][j];
      }
    }
  }
  double z[6];
  for (int i = 0; i < q; ++i) {
    double s = rhs[i];
    for (int k = 0; k < i; ++k) s -= L[i][k] * z[k];
    z[i] = s / L[i][i];
  }
  for (int i = q - 1; i >= 0; --i) {
    double s = z[i];
    for (int k = i + 1; k < q; ++k) s -= L[k][i] * y[k];
    y[i] = s / L[i][i];
  }
  return true;
}

}  // namespace

QpOutcome nearest_active_set(const VecM& base, const MatMM& N, int r, const TensionBounds& bounds,
                             Vec6& lambda, int& iterations) {
  Constraints c;
  c.m = static_cast<int>(base.size());
  c.r = r;
  c.N = &N;
  const double tol = bound_tolerance(bounds);
  double x[6] = {0, 0, 0, 0, 0, 0};
  lambda.setZero();
  iterations = 0;
  for (int i = 0; i < c.m; ++i) {
    c.b[2 * i] = bounds.lo[i] - base[i];
    c.b[2 * i + 1] = base[i] - bounds.hi[i];
    // A cable the null space cannot move: its bounds are a fixed verdict, not a constraint.
    c.skip[i] = N.row(i).head(r).squaredNorm() < 1e-24;
    if (c.skip[i] && (c.b[2 * i] > tol || c.b[2 * i + 1] > tol)) return QpOutcome::Infeasible;
  }
  int act[6];
  double u[6];
  bool is_active[2 * kMaxCables] = {};
  int q = 0;
  const int max_iter = 20 * (2 * c.m + r);
  auto store = [&] {
    for (int j = 0; j < r; ++j) lambda[j] = x[j];
  };
  while (true) {
    // Most violated inactive constraint.
    int p = -1;
    double sp = -tol;
    for (int k = 0; k < 2 * c.m; ++k) {
      if (is_active[k] || c.skip[k / 2]) continue;
      const double s = c.a_dot(k, x) - c.b[k];
      if (s < sp) {
        sp = s;
        p = k;
      }
    }
    if (p < 0) {
      store();
      return QpOutcome::Optimal;
    }
    double up = 0.0;
    while (true) {
      if (++iterations > max_iter) {
        store();
        return QpOutcome::IterationLimit;
      }
      // Dual direction rv = Gram^-1 N_A^T a_p, primal direction z = a_p - N_A rv.
      double rhs[6], rv[6], z[6] = {0, 0, 0, 0, 0, 0};
      for (int j = 0; j < q; ++j) rhs[j] = c.a_dot_a(act[j], p);
      if (q > 0 && !solve_gram(c, act, q, rhs, rv)) {
        store();
        return QpOutcome::IterationLimit;  // dependent active set: cannot happen in exact G-I
      }
      c.add_a(p, 1.0, z);
      for (int j = 0; j < q; ++j) c.add_a(act[j], -rv[j], z);
      const double zz = c.a_dot(p, z);  // = |z|^2, z being a projection of a_p
      const double app = c.a_dot_a(p, p);
      // With r active normals z vanishes in exact arithmetic; do not let rounding add more.
      const bool full = q < r && zz > 1e-12 * app;
      const double inf = std::numeric_limits<double>::infinity();
      const double t2 = full ? -(c.a_dot(p, x) - c.b[p]) / zz : inf;
      double t1 = inf;
      int l = -1;
      for (int j = 0; j < q; ++j)
        if (rv[j] > 1e-14 && u[j] / rv[j] < t1) {
          t1 = u[j] / rv[j];
          l = j;
        }
      if (!full && l < 0) {  // a_p is a nonnegative combination of the active normals
        store();
        return QpOutcome::Infeasible;
      }
      const double step = std::min(t1, t2);
      if (full)
        for (int j = 0; j < r; ++j) x[j] += step * z[j];
      for (int j = 0; j < q; ++j) u[j] -= step * rv[j];
      up += step;
      if (full && t2 <= t1) {
        act[q] = p;
        u[q] = up;
        is_active[p] = true;
        ++q;
        // Recompute the iterate exactly: min-norm point of {a_A . lambda = b_A}.
        double bA[6], w[6];
        for (int j = 0; j < q; ++j) bA[j] = c.b[act[j]];
        if (solve_gram(c, act, q, bA, w)) {
          for (int j = 0; j < r; ++j) x[j] = 0.0;
          for (int j = 0; j < q; ++j) {
            c.add_a(act[j], w[j], x);
            u[j] = std::max(w[j], 0.0);
          }
        }
        break;
      }
      // Partial step: constraint l leaves the active set.
      is_active[act[l]] = false;
      for (int j = l; j + 1 < q; ++j) {
        act[j] = act[j + 1];
        u[j] = u[j + 1];
      }
      --q;
    }
  }
}

}  // namespace cdpr::detail
