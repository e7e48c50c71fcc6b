// The exact minimum-2-norm tension distribution for m = n + 2 cables (Gouttefarde, Lamaury,
// Reichert, Bruckmann, IEEE T-RO 2015), and the exact minimum-violation compromise / uniform
// slack used when the polygon is empty and by the workspace analysis.
//
// Geometry. t = base + N lambda with N (m x 2) an orthonormal basis of null(W). Each cable gives
// a strip lo_i <= base_i + n_i . lambda <= hi_i (n_i = row i of N), i.e. two half-planes; their
// intersection is a convex polygon P in the lambda-plane. When base = W^+ F (orthogonal to
// null(W)), |t|^2 = |base|^2 + |lambda|^2, so the optimum is the point of P nearest the origin;
// for the tension guard base is the controller's t and |dt| = |lambda|: the same question.
// The nearest point is either the origin (if it is in P) or lies on a line a . lambda = b that
// the origin violates (b > 0): at the optimum lambda* = sum mu_k a_k over the active lines with
// mu_k >= 0, so |lambda*|^2 = sum mu_k b_k > 0 needs some active line with b_k > 0. On such a
// line, lambda = p + s d (p the projection of the origin, d along the line, p . d = 0) has
// |lambda|^2 = |p|^2 + s^2 |d|^2, and the other strips cut it to an interval [s_lo, s_hi] (the
// polygon's edge on that line). Its point nearest the origin is s = clamp(0, s_lo, s_hi): the
// projection itself if it lies on the edge (then it is the optimum: one active constraint with
// a positive multiplier), else the edge's end vertex. The optimum is the best of these points
// over the violated lines; if every such edge is empty, so is P. Cost O(m) per violated line,
// no iteration, no tolerance other than the feasibility test.
#include <algorithm>
#include <cmath>
#include <limits>

#include "cdpr/tension/tension_distribution.hpp"
#include "solve_augmented.hpp"

namespace cdpr::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The polygon's strips lo_i <= n_i . lambda <= hi_i (the tolerance folded into lo and hi) and the
// lines the origin violates. Constraint k: cable k / 2, its lower line (n . lambda >= t_min -
// base) for even k, its upper line for odd k.
struct Strips {
  int m = 0;
  double tol = 0.0;
  double nx[kMaxCables], ny[kMaxCables], nnr[kMaxCables], lo[kMaxCables], hi[kMaxCables];
  double b[kMaxCables];   ///< right-hand side of the line of cable i that the origin violates
  double p2[kMaxCables];  ///< squared distance of that line from the origin
  int kid[kMaxCables];    ///< its constraint
  int viol[kMaxCables];   ///< the violating cables, nv of them
  int nv = 0;
  int first = -1;  ///< the violated line farthest from the origin
};

// Fills the strips; true if the origin is in every one (the unconstrained optimum).
bool load_strips(const VecM& base, const MatMM& N, const TensionBounds& bounds, double tol,
                 Strips& s) {
  s.m = static_cast<int>(base.size());
  s.tol = tol;
  bool inside = true;
  for (int i = 0; i < s.m; ++i) {
    s.nx[i] = N(i, 0);
    s.ny[i] = N(i, 1);
    s.nnr[i] = s.nx[i] * s.nx[i] + s.ny[i] * s.ny[i];
    s.lo[i] = bounds.lo[i] - base[i] - tol;  // tolerance folded in once
    s.hi[i] = bounds.hi[i] - base[i] + tol;
    inside = inside && s.lo[i] <= 0.0 && s.hi[i] >= 0.0;
  }
  return inside;
}

// The lines the origin violates. False if one belongs to a cable the null space cannot move:
// then the polygon is empty.
bool find_violated(Strips& s) {
  const double tol = s.tol;
  for (int i = 0; i < s.m; ++i) {
    if (s.lo[i] + tol > 0.0) {
      s.b[i] = s.lo[i] + tol;
      s.kid[i] = 2 * i;
    } else if (s.hi[i] - tol < 0.0) {
      s.b[i] = s.hi[i] - tol;
      s.kid[i] = 2 * i + 1;
    } else {
      continue;
    }
    if (s.nnr[i] < 1e-24) return false;  // out of bounds and immovable
    s.p2[i] = s.b[i] * s.b[i] / s.nnr[i];
    if (s.first < 0 || s.p2[i] > s.p2[s.first]) s.first = i;
    s.viol[s.nv++] = i;
  }
  return true;
}

// Warm start from the previous call's optimal vertex (lines hint[0], hint[1]): accepted only
// if it is the optimum here, i.e. the KKT conditions hold (lambda = mu_1 a_1 + mu_2 a_2 with
// mu >= 0 and every other strip satisfied without tolerance). The optimum is unique (strictly
// convex objective), so an accepted warm start is the cold start's answer up to rounding.
bool warm_start(const Strips& s, const VecM& base, const TensionBounds& bounds, const int hint[2],
                Eigen::Vector2d& lambda) {
  const int m = s.m;
  if (!(hint[0] >= 0 && hint[1] >= 0 && hint[0] / 2 < m && hint[1] / 2 < m &&
        hint[0] / 2 != hint[1] / 2))
    return false;
  double ax[2], ay[2], bb[2];
  for (int q = 0; q < 2; ++q) {
    const int i = hint[q] / 2;
    const double sg = hint[q] % 2 == 0 ? 1.0 : -1.0;
    ax[q] = sg * s.nx[i];
    ay[q] = sg * s.ny[i];
    bb[q] = hint[q] % 2 == 0 ? bounds.lo[i] - base[i] : base[i] - bounds.hi[i];  // a.lambda >= bb
  }
  const double det = ax[0] * ay[1] - ay[0] * ax[1];
  const double n0 = ax[0] * ax[0] + ay[0] * ay[0], n1 = ax[1] * ax[1] + ay[1] * ay[1];
  if (!(det * det > 1e-12 * n0 * n1)) return false;  // near-parallel lines
  const double vx = (bb[0] * ay[1] - ay[0] * bb[1]) / det;
  const double vy = (ax[0] * bb[1] - bb[0] * ax[1]) / det;
  // mu from [a_1 a_2] mu = v.
  const double mu0 = (vx * ay[1] - ax[1] * vy) / det;
  const double mu1 = (ax[0] * vy - ay[0] * vx) / det;
  bool ok = mu0 >= 0.0 && mu1 >= 0.0;
  for (int h = 0; h < m && ok; ++h) {
    if (h == hint[0] / 2 || h == hint[1] / 2) continue;
    const double th = s.nx[h] * vx + s.ny[h] * vy;
    ok = th >= s.lo[h] + s.tol && th <= s.hi[h] - s.tol;
  }
  if (ok) lambda = Eigen::Vector2d(vx, vy);
  return ok;
}

// The polygon's edge on the line of cable i, lambda = p + s d: [s_lo, s_hi] with the tolerance
// (decides emptiness) and [e_lo, e_hi] without it (places the vertex exactly on the true line,
// even for near-parallel strips).
struct Edge {
  double s_lo = -kInf, s_hi = kInf, e_lo = -kInf, e_hi = kInf;
};

// False if the line misses the polygon.
bool edge_on_line(const Strips& s, int i, double px, double py, double dx, double dy, Edge& e) {
  const double nn = s.nnr[i];
  for (int h = 0; h < s.m && e.s_lo <= e.s_hi; ++h) {
    if (h == i) continue;
    const double c = s.nx[h] * px + s.ny[h] * py;
    const double g = s.nx[h] * dx + s.ny[h] * dy;
    // Parallel (or within kPolygonParallel rad of it) strip: all or nothing. Symmetric poses
    // give cables with equal null-space rows; there the intersection s = (lo - c) / g is
    // rounding noise divided by a tiny g, and taking it would move the point far along the
    // line. (Compared squared: no square root in the inner loop.)
    if (g * g <= kPolygonParallel * kPolygonParallel * nn * s.nnr[h]) {
      if (c < s.lo[h] || c > s.hi[h]) e.s_lo = e.s_hi + 1.0;
      continue;
    }
    const double ig = 1.0 / g;
    const double s1 = (s.lo[h] - c) * ig, s2 = (s.hi[h] - c) * ig;
    const double e1 = (s.lo[h] + s.tol - c) * ig, e2 = (s.hi[h] - s.tol - c) * ig;
    const bool pos = g > 0.0;
    e.s_lo = std::max(e.s_lo, pos ? s1 : s2);
    e.s_hi = std::min(e.s_hi, pos ? s2 : s1);
    e.e_lo = std::max(e.e_lo, pos ? e1 : e2);
    e.e_hi = std::min(e.e_hi, pos ? e2 : e1);
  }
  return !(e.s_lo > e.s_hi);
}

// The best point found on the violated lines: its squared distance, its line (-1: a sliver's
// middle, no warm start) and which end of that line's edge it is (-1 lower, 1 upper, 0 neither).
struct Nearest {
  double d2 = kInf;
  int line = -1, end = 0;
};

// The optimum is at least as far from the origin as every violated line, so only the line
// farthest away (`first`) can hold it at its projection: that line is tried first, and a line
// no nearer to the origin than the best candidate so far cannot improve on it.
Nearest nearest_on_edges(const Strips& s, Eigen::Vector2d& lambda) {
  Nearest best;
  for (int q = -1; q < s.nv; ++q) {
    const int i = q < 0 ? s.first : s.viol[q];
    if (q >= 0 && (i == s.first || s.p2[i] >= best.d2)) continue;
    const double nn = s.nnr[i];
    const double px = s.nx[i] * s.b[i] / nn, py = s.ny[i] * s.b[i] / nn;  // origin's projection
    const double dx = -s.ny[i], dy = s.nx[i];                             // along the line
    Edge e;
    if (!edge_on_line(s, i, px, py, dx, dy, e)) continue;
    // Empty only within the tolerance: a sliver, take its middle.
    const double t = e.e_lo <= e.e_hi ? std::clamp(0.0, e.e_lo, e.e_hi) : 0.5 * (e.e_lo + e.e_hi);
    const double d2 = s.p2[i] + t * t * nn;
    if (d2 < best.d2) {
      best.d2 = d2;
      lambda = Eigen::Vector2d(px + t * dx, py + t * dy);
      best.line = e.e_lo <= e.e_hi ? i : -1;
      best.end = t == 0.0 ? 0 : t == e.e_lo ? -1 : t == e.e_hi ? 1 : 0;
      if (t == 0.0) break;  // projection on the edge: the KKT optimum
    }
  }
  return best;
}

// The constraint that ends the edge of line i at its end `end` (-1: none when end is 0), found
// again once for the warm start, off the hot loop.
int edge_end_constraint(const Strips& s, int i, int end) {
  const double px = s.nx[i] * s.b[i] / s.nnr[i], py = s.ny[i] * s.b[i] / s.nnr[i];
  const double dx = -s.ny[i], dy = s.nx[i];
  double e = end < 0 ? -kInf : kInf;
  int id = -1;
  for (int h = 0; h < s.m && end != 0; ++h) {
    if (h == i) continue;
    const double c = s.nx[h] * px + s.ny[h] * py, g = s.nx[h] * dx + s.ny[h] * dy;
    if (g * g <= kPolygonParallel * kPolygonParallel * s.nnr[i] * s.nnr[h]) continue;
    const bool pos = g > 0.0;
    const bool lower_end = (end < 0) == pos;  // this strip's lower line bounds that end
    const double v = ((lower_end ? s.lo[h] + s.tol : s.hi[h] - s.tol) - c) / g;
    if (end < 0 ? v > e : v < e) {
      e = v;
      id = lower_end ? 2 * h : 2 * h + 1;
    }
  }
  return id;
}

}  // namespace

bool nearest_in_polygon(const VecM& base, const MatMM& N, const TensionBounds& bounds,
                        Eigen::Vector2d& lambda, int* active) {
  return nearest_in_polygon(base, N, bounds, bound_tolerance(bounds), lambda, active);
}

bool nearest_in_polygon(const VecM& base, const MatMM& N, const TensionBounds& bounds, double tol,
                        Eigen::Vector2d& lambda, int* active) {
  Strips s;
  const bool inside = load_strips(base, N, bounds, tol, s);
  int hint[2] = {-1, -1};
  if (active != nullptr) {
    hint[0] = active[0];
    hint[1] = active[1];
    active[0] = active[1] = -1;
  }
  if (inside) {  // the unconstrained optimum
    lambda.setZero();
    return true;
  }
  if (!find_violated(s)) return false;
  if (warm_start(s, base, bounds, hint, lambda)) {
    if (active != nullptr) {
      active[0] = hint[0];
      active[1] = hint[1];
    }
    return true;
  }
  const Nearest best = nearest_on_edges(s, lambda);
  if (best.d2 == kInf) return false;
  if (active != nullptr && best.line >= 0) {
    active[0] = s.kid[best.line];
    active[1] = edge_end_constraint(s, best.line, best.end);
  }
  return true;
}

// max_{lambda, sigma} sigma  s.t.  sigma <= c_k + d_k . lambda for the 2m slack functions
// (c = base_i - lo_i, d = n_i; c = hi_i - base_i, d = -n_i). sigma is bounded (the two slacks
// of a cable sum to hi_i - lo_i) and the feasible set holds no line (N has full column rank),
// so the optimum is a vertex: r + 1 independent constraints tight. Every (r+1)-subset is tried
// and each candidate scored by its true min slack, so the best score is the exact optimum.
// Cost C(2m, r+1) small solves: 560 for m = 8.
double max_uniform_slack(const VecM& base, const MatMM& N, int r, const TensionBounds& bounds,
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
      s = std::min({s, ti - bounds.lo[i], bounds.hi[i] - ti});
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
      a[row][n] = k % 2 == 0 ? bounds.lo[i] - base[i] : base[i] - bounds.hi[i];
    }
    if (solve_augmented(a, n, x, 1e-12)) {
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
