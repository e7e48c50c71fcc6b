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

bool nearest_in_polygon(const VecM& base, const MatMM& N, const TensionBounds& bounds,
                        Eigen::Vector2d& lambda, int* active) {
  return nearest_in_polygon(base, N, bounds, bound_tolerance(bounds), lambda, active);
}

bool nearest_in_polygon(const VecM& base, const MatMM& N, const TensionBounds& bounds, double tol,
                        Eigen::Vector2d& lambda, int* active) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int m = static_cast<int>(base.size());
  double nx[kMaxCables], ny[kMaxCables], nnr[kMaxCables], lo[kMaxCables], hi[kMaxCables];
  bool inside = true;
  for (int i = 0; i < m; ++i) {
    nx[i] = N(i, 0);
    ny[i] = N(i, 1);
    nnr[i] = nx[i] * nx[i] + ny[i] * ny[i];
    lo[i] = bounds.lo[i] - base[i] - tol;  // tolerance folded in once
    hi[i] = bounds.hi[i] - base[i] + tol;
    inside = inside && lo[i] <= 0.0 && hi[i] >= 0.0;
  }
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
  // Constraint k: cable k / 2, lower line (n . lambda >= t_min - base) for even k, upper line
  // for odd k. b[i]: the right-hand side of the line of cable i the origin violates.
  double b[kMaxCables], p2[kMaxCables];
  int viol[kMaxCables], kid[kMaxCables], nv = 0, first = -1;
  for (int i = 0; i < m; ++i) {
    if (lo[i] + tol > 0.0) {
      b[i] = lo[i] + tol;
      kid[i] = 2 * i;
    } else if (hi[i] - tol < 0.0) {
      b[i] = hi[i] - tol;
      kid[i] = 2 * i + 1;
    } else {
      continue;
    }
    if (nnr[i] < 1e-24) return false;  // a cable the null space cannot move, out of bounds
    p2[i] = b[i] * b[i] / nnr[i];      // squared distance of the line from the origin
    if (first < 0 || p2[i] > p2[first]) first = i;
    viol[nv++] = i;
  }

  // Warm start from the previous call's optimal vertex (lines hint[0], hint[1]): accepted only
  // if it is the optimum here, i.e. the KKT conditions hold (lambda = mu_1 a_1 + mu_2 a_2 with
  // mu >= 0 and every other strip satisfied without tolerance). The optimum is unique (strictly
  // convex objective), so an accepted warm start is the cold start's answer up to rounding.
  if (hint[0] >= 0 && hint[1] >= 0 && hint[0] / 2 < m && hint[1] / 2 < m &&
      hint[0] / 2 != hint[1] / 2) {
    double ax[2], ay[2], bb[2];
    for (int q = 0; q < 2; ++q) {
      const int i = hint[q] / 2;
      const double sg = hint[q] % 2 == 0 ? 1.0 : -1.0;
      ax[q] = sg * nx[i];
      ay[q] = sg * ny[i];
      bb[q] = hint[q] % 2 == 0 ? bounds.lo[i] - base[i] : base[i] - bounds.hi[i];  // a.lambda >= bb
    }
    const double det = ax[0] * ay[1] - ay[0] * ax[1];
    const double n0 = ax[0] * ax[0] + ay[0] * ay[0], n1 = ax[1] * ax[1] + ay[1] * ay[1];
    if (det * det > 1e-12 * n0 * n1) {  // not near-parallel lines
      const double vx = (bb[0] * ay[1] - ay[0] * bb[1]) / det;
      const double vy = (ax[0] * bb[1] - bb[0] * ax[1]) / det;
      // mu from [a_1 a_2] mu = v.
      const double mu0 = (vx * ay[1] - ax[1] * vy) / det;
      const double mu1 = (ax[0] * vy - ay[0] * vx) / det;
      bool ok = mu0 >= 0.0 && mu1 >= 0.0;
      for (int h = 0; h < m && ok; ++h) {
        if (h == hint[0] / 2 || h == hint[1] / 2) continue;
        const double th = nx[h] * vx + ny[h] * vy;
        ok = th >= lo[h] + tol && th <= hi[h] - tol;
      }
      if (ok) {
        lambda = Eigen::Vector2d(vx, vy);
        if (active != nullptr) {
          active[0] = hint[0];
          active[1] = hint[1];
        }
        return true;
      }
    }
  }

  // The optimum is at least as far from the origin as every violated line, so only the line
  // farthest away (`first`) can hold it at its projection: that line is tried first, and a line
  // no nearer to the origin than the best candidate so far cannot improve on it.
  double best = kInf;
  int best_line = -1, best_end = 0;
  for (int q = -1; q < nv; ++q) {
    const int i = q < 0 ? first : viol[q];
    if (q >= 0 && (i == first || p2[i] >= best)) continue;
    const double nn = nnr[i];
    const double px = nx[i] * b[i] / nn, py = ny[i] * b[i] / nn;  // projection of the origin
    const double dx = -ny[i], dy = nx[i];                         // along the line
    // Edge on this line: [s_lo, s_hi] with the tolerance (decides emptiness) and [e_lo, e_hi]
    // without it (places the vertex exactly on the true line, even for near-parallel strips).
    double s_lo = -kInf, s_hi = kInf, e_lo = -kInf, e_hi = kInf;
    for (int h = 0; h < m && s_lo <= s_hi; ++h) {
      if (h == i) continue;
      const double c = nx[h] * px + ny[h] * py;
      const double g = nx[h] * dx + ny[h] * dy;
      // Parallel (or within kPolygonParallel rad of it) strip: all or nothing. Symmetric poses
      // give cables with equal null-space rows; there the intersection s = (lo - c) / g is
      // rounding noise divided by a tiny g, and taking it would move the point far along the
      // line. (Compared squared: no square root in the inner loop.)
      if (g * g <= kPolygonParallel * kPolygonParallel * nn * nnr[h]) {
        if (c < lo[h] || c > hi[h]) s_lo = s_hi + 1.0;
        continue;
      }
      const double ig = 1.0 / g;
      const double s1 = (lo[h] - c) * ig, s2 = (hi[h] - c) * ig;
      const double e1 = (lo[h] + tol - c) * ig, e2 = (hi[h] - tol - c) * ig;
      const bool pos = g > 0.0;
      s_lo = std::max(s_lo, pos ? s1 : s2);
      s_hi = std::min(s_hi, pos ? s2 : s1);
      e_lo = std::max(e_lo, pos ? e1 : e2);
      e_hi = std::min(e_hi, pos ? e2 : e1);
    }
    if (s_lo > s_hi) continue;  // the line misses the polygon
    // Empty only within the tolerance: a sliver, take its middle.
    const double s = e_lo <= e_hi ? std::clamp(0.0, e_lo, e_hi) : 0.5 * (e_lo + e_hi);
    const double d2 = p2[i] + s * s * nn;
    if (d2 < best) {
      best = d2;
      lambda = Eigen::Vector2d(px + s * dx, py + s * dy);
      // For the warm start: the line and which end of its edge (a sliver's middle: none).
      best_line = e_lo <= e_hi ? i : -1;
      best_end = s == 0.0 ? 0 : s == e_lo ? -1 : s == e_hi ? 1 : 0;
      if (s == 0.0) break;  // projection on the edge: the KKT optimum
    }
  }
  if (best == kInf) return false;
  if (active != nullptr && best_line >= 0) {
    // The constraint that ends the edge at the optimum, found again (once, off the hot loop).
    const int i = best_line;
    const double px = nx[i] * b[i] / nnr[i], py = ny[i] * b[i] / nnr[i];
    const double dx = -ny[i], dy = nx[i];
    double e = best_end < 0 ? -kInf : kInf;
    int id = -1;
    for (int h = 0; h < m && best_end != 0; ++h) {
      if (h == i) continue;
      const double c = nx[h] * px + ny[h] * py, g = nx[h] * dx + ny[h] * dy;
      if (g * g <= kPolygonParallel * kPolygonParallel * nnr[i] * nnr[h]) continue;
      const bool pos = g > 0.0;
      const bool lower_end = (best_end < 0) == pos;  // this strip's lower line bounds that end
      const double v = ((lower_end ? lo[h] + tol : hi[h] - tol) - c) / g;
      if (best_end < 0 ? v > e : v < e) {
        e = v;
        id = lower_end ? 2 * h : 2 * h + 1;
      }
    }
    active[0] = kid[i];
    active[1] = id;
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
