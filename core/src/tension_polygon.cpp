// The exact minimum-2-norm tension distribution for m = n + 2 cables (Gouttefarde, Lamaury,
// Reichert, Bruckmann, IEEE T-RO 2015), and the exact minimum-violation compromise / uniform
// slack used when the polygon is empty and by the workspace analysis.
//
// Geometry. t = base + N lambda with N (m x 2) an orthonormal basis of null(W). Each cable gives
// a strip t_min <= base_i + n_i . lambda <= t_max (n_i = row i of N), i.e. two half-planes; their
// intersection is a convex polygon P in the lambda-plane. When base = W^+ F (orthogonal to
// null(W)), |t|^2 = |base|^2 + |lambda|^2, so the optimum is the point of P nearest the origin;
// for the tension guard base is the controller's t and |dt| = |lambda|: the same question.
// The nearest point is (KKT, at most two active constraints, all multipliers >= 0):
//   1. the origin, if it is in P;
//   2. else the projection of the origin onto a violated line a . lambda = b (b > 0 for
//      a . lambda >= b; multiplier b / |a|^2 > 0) that lies in P;
//   3. else a vertex where two lines meet, one of them violated at the origin, with
//      lambda = mu_1 a_1 + mu_2 a_2, mu >= 0, that lies in P.
// The first candidate that passes is the unique optimum: no search over all candidates, no
// iteration, no tolerance other than the feasibility test. If none passes, P is empty.
#include <algorithm>
#include <cmath>
#include <limits>

#include "cdpr/tension_distribution.hpp"

namespace cdpr::detail {
namespace {

// Shared with tension_distribution.cpp's bound check (same formula).
double feas_tol(double t_min, double t_max) {
  return 1e-11 * std::max({1.0, std::abs(t_min), std::abs(t_max)});
}

struct Strips {
  int m = 0;
  double nx[kMaxCables], ny[kMaxCables];  // rows of N
  double lo[kMaxCables], hi[kMaxCables];  // lo_i <= n_i . lambda <= hi_i
  double tol = 0.0;

  bool contains(double x, double y) const {
    for (int i = 0; i < m; ++i) {
      const double v = nx[i] * x + ny[i] * y;
      if (v < lo[i] - tol || v > hi[i] + tol) return false;
    }
    return true;
  }
  // Line k (0 <= k < 2m) as a . lambda >= b: k = 2i lower bound of cable i, 2i + 1 upper bound.
  void line(int k, double& ax, double& ay, double& b) const {
    const int i = k / 2;
    if (k % 2 == 0) {
      ax = nx[i];
      ay = ny[i];
      b = lo[i];
    } else {
      ax = -nx[i];
      ay = -ny[i];
      b = -hi[i];
    }
  }
};

}  // namespace

bool nearest_in_polygon(const VecM& base, const MatMM& N, double t_min, double t_max,
                        Eigen::Vector2d& lambda) {
  Strips s;
  s.m = static_cast<int>(base.size());
  s.tol = feas_tol(t_min, t_max);
  for (int i = 0; i < s.m; ++i) {
    s.nx[i] = N(i, 0);
    s.ny[i] = N(i, 1);
    s.lo[i] = t_min - base[i];
    s.hi[i] = t_max - base[i];
  }
  // 1. The unconstrained optimum.
  if (s.contains(0.0, 0.0)) {
    lambda.setZero();
    return true;
  }
  // Lines violated at the origin (b > 0); a cable whose row of N vanishes cannot be moved,
  // and if it is out of bounds the polygon is empty.
  int viol[2 * kMaxCables];
  int nv = 0;
  for (int k = 0; k < 2 * s.m; ++k) {
    double ax, ay, b;
    s.line(k, ax, ay, b);
    if (b <= 0.0) continue;
    if (ax * ax + ay * ay < 1e-24) {
      if (b > s.tol) return false;
      continue;
    }
    viol[nv++] = k;
  }
  // 2. Projections of the origin onto the violated lines.
  for (int q = 0; q < nv; ++q) {
    double ax, ay, b;
    s.line(viol[q], ax, ay, b);
    const double c = b / (ax * ax + ay * ay);
    if (s.contains(c * ax, c * ay)) {
      lambda = Eigen::Vector2d(c * ax, c * ay);
      return true;
    }
  }
  // 3. Vertices on a violated line with both KKT multipliers >= 0.
  for (int q = 0; q < nv; ++q) {
    double ax, ay, b;
    s.line(viol[q], ax, ay, b);
    const double na = std::hypot(ax, ay);
    for (int k = 0; k < 2 * s.m; ++k) {
      if (k / 2 == viol[q] / 2) continue;  // the same cable's other line is parallel
      double cx, cy, d;
      s.line(k, cx, cy, d);
      const double det = ax * cy - ay * cx;
      if (std::abs(det) <= 1e-12 * na * std::hypot(cx, cy)) continue;
      // Solve a . v = b, c . v = d (Cramer).
      const double vx = (b * cy - ay * d) / det;
      const double vy = (ax * d - b * cx) / det;
      // v = mu_a a + mu_c c.
      const double mu_a = (vx * cy - vy * cx) / det;
      const double mu_c = (ax * vy - ay * vx) / det;
      if (mu_a < 0.0 || mu_c < 0.0) continue;
      if (s.contains(vx, vy)) {
        lambda = Eigen::Vector2d(vx, vy);
        return true;
      }
    }
  }
  return false;
}

namespace {

// Gaussian elimination with partial pivoting on an n x (n+1) augmented system, n <= 7.
bool solve_small(double (&a)[7][8], int n, double (&x)[7]) {
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r)
      if (std::abs(a[r][c]) > std::abs(a[p][c])) p = r;
    if (std::abs(a[p][c]) < 1e-12) return false;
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

}  // namespace

// max_{lambda, sigma} sigma  s.t.  sigma <= c_k + d_k . lambda for the 2m slack functions
// (c = base_i - t_min, d = n_i; c = t_max - base_i, d = -n_i). sigma is bounded (the two slacks
// of a cable sum to t_max - t_min) and the feasible set holds no line (N has full column rank),
// so the optimum is a vertex: r + 1 independent constraints tight. Every (r+1)-subset is tried
// and each candidate scored by its true min slack, so the best score is the exact optimum.
// Cost C(2m, r+1) small solves: 560 for m = 8.
double max_uniform_slack(const VecM& base, const MatMM& N, int r, double t_min, double t_max,
                         Vec6& lambda) {
  const int m = static_cast<int>(base.size());
  const int K = 2 * m, n = r + 1;
  lambda.setZero();
  double best = -std::numeric_limits<double>::infinity();
  if (r < 1 || r > 6 || n > K) return best;
  auto slack_at = [&](const double* lam) {
    double s = std::numeric_limits<double>::infinity();
    for (int i = 0; i < m; ++i) {
      double ti = base[i];
      for (int j = 0; j < r; ++j) ti += N(i, j) * lam[j];
      s = std::min({s, ti - t_min, t_max - ti});
    }
    return s;
  };
  int idx[7];
  for (int k = 0; k < n; ++k) idx[k] = k;
  while (true) {
    double a[7][8], x[7];
    for (int row = 0; row < n; ++row) {
      const int k = idx[row], i = k / 2;
      const double sign = k % 2 == 0 ? 1.0 : -1.0;
      // d . lambda - sigma = -c
      for (int j = 0; j < r; ++j) a[row][j] = sign * N(i, j);
      a[row][r] = -1.0;
      a[row][n] = k % 2 == 0 ? t_min - base[i] : base[i] - t_max;
    }
    if (solve_small(a, n, x)) {
      const double s = slack_at(x);
      if (s > best) {
        best = s;
        for (int j = 0; j < r; ++j) lambda[j] = x[j];
      }
    }
    // Next combination in lexicographic order.
    int p = n - 1;
    while (p >= 0 && idx[p] == K - n + p) --p;
    if (p < 0) break;
    ++idx[p];
    for (int q = p + 1; q < n; ++q) idx[q] = idx[q - 1] + 1;
  }
  return best;
}

}  // namespace cdpr::detail
