// Redundancy resolution: input checks, the shared factorisation of W, the null-space solve and
// the tension guard, of which the methods in core/src/tension/methods/ are made. The exact
// polygon is in tension_polygon.cpp, the active-set QP in tension_active_set.cpp, the Ceres
// reference in tension_reference.cpp.
#include "cdpr/tension/tension_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cdpr {
namespace {

bool all_finite(const VecM& v) {
  for (int i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

bool inputs_finite(const Mat6M& W, const Vec6& F) {
  // 0 * x is NaN exactly for x = +-inf or NaN: one branch-free sum instead of 6 (m + 1) tests.
  return std::isfinite((W.array() * 0.0).sum() + (F.array() * 0.0).sum());
}

// Common checks. Fills t with the fallback and returns false (with `res` set) on bad input.
// Also gives tol = detail::bound_tolerance(b), from the same pass over the bounds.
bool check_inputs(const Mat6M& W, const TensionBounds& b, VecM& t, TdResult& res, double& tol) {
  const int m = static_cast<int>(W.cols());
  bool bounds_ok = b.lo.size() == m && b.hi.size() == m;
  double scale = 1.0;
  if (bounds_ok) {
    for (int i = 0; i < m; ++i) {  // branch-free: every cable is read anyway
      const double lo = b.lo[i], hi = b.hi[i];
      bounds_ok &= std::isfinite(lo) & std::isfinite(hi) & (lo <= hi);
      scale = std::max(scale, std::max(std::abs(lo), std::abs(hi)));
    }
  }
  tol = 1e-11 * scale;
  // The fallback t = lo needs finite lower bounds of the right size; else zeros.
  if (bounds_ok || (b.lo.size() == m && all_finite(b.lo)))
    t = b.lo;
  else
    t.setZero(m);
  if (!bounds_ok || m == 0) {
    res.status = TdStatus::InvalidInput;
    return false;
  }
  return true;
}

// Solves the null-space problem min |lambda| s.t. lo <= base + N lambda <= hi. On success
// `t` = base + N lambda. On failure `t` = the compromise (documented in the header).
// compromise = false: an empty polygon returns Infeasible with t = base (no compromise search).
// polygon = false: the active set for every r.
TdStatus solve_null_space(bool polygon, const detail::WFactor& f, const TensionBounds& b,
                          double tol_b, const VecM& base, VecM& t, int& iterations, int* active,
                          bool compromise) {
  using detail::max_violation;
  const int r = f.r;
  t = base;
  iterations = 0;
  if (r == 0) return max_violation(base, b) <= tol_b ? TdStatus::Optimal : TdStatus::Infeasible;
  if (polygon && r == 2) {
    Eigen::Vector2d lam;
    if (detail::nearest_in_polygon(base, f.N, b, tol_b, lam, active)) {
      t.noalias() += f.N.leftCols<2>() * lam;
      // Defensive check, O(m): a degenerate polygon must never yield out-of-bound tensions
      // reported as optimal; if it does, the active-set method below decides. The polygon treats
      // strips within kPolygonParallel (sine of the angle) of its edge's line as parallel: it
      // never intersects them (the crossing would be rounding noise over a tiny divisor). A
      // strip h ignored on the line of cable i is off that line at lambda by at most
      // kPolygonParallel |n_h| |lambda - p| <= kPolygonParallel |lambda| (N is orthonormal, so
      // |n_h| <= 1, and the projection p is orthogonal to the line). The check allows exactly
      // that on top of the feasibility tolerance (~5e-8 N at |lambda| = 50 N), so the fallback
      // runs only for a genuinely wrong vertex, not for the rule's own accepted error.
      const double tol = tol_b + detail::kPolygonParallel * lam.norm();
      if (max_violation(t, b) <= tol) return TdStatus::Optimal;
      t = base;
      if (active != nullptr) active[0] = active[1] = -1;
    } else {
      if (!compromise) return TdStatus::Infeasible;
      Vec6 l6;
      detail::max_uniform_slack(base, f.N, r, b, l6);
      t.noalias() += f.N.leftCols<2>() * l6.head<2>();
      return TdStatus::Infeasible;
    }
  }
  Vec6 lam;
  const detail::QpOutcome out = detail::nearest_active_set(base, f.N, r, b, lam, iterations);
  if (out == detail::QpOutcome::Infeasible && !compromise) {
    t = base;
    return TdStatus::Infeasible;
  }
  if (out == detail::QpOutcome::Infeasible && r <= 3)
    detail::max_uniform_slack(base, f.N, r, b, lam);
  t.noalias() += f.N.leftCols(r) * lam.head(r);
  switch (out) {
    case detail::QpOutcome::Optimal:
      return TdStatus::Optimal;
    case detail::QpOutcome::Infeasible:
      return TdStatus::Infeasible;
    default:
      return TdStatus::NotConverged;
  }
}

void finish(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t, TdResult& res) {
  using detail::max_violation;
  if (!all_finite(t)) {  // safety net: never hand NaN to a controller
    t = b.lo;
    res.status = TdStatus::Degenerate;
  }
  // W t - F column by column in fixed-size 6-vectors (vectorised; Eigen's product with the
  // dynamic-width W is not unrolled).
  Vec6 r = -F;
  for (int i = 0; i < t.size(); ++i) r.noalias() += W.col(i) * t[i];
  res.residual_N = r.norm();
  res.bound_violation_N = std::max(0.0, max_violation(t, b));
}

}  // namespace

namespace detail {

double max_violation(const VecM& t, const TensionBounds& b) {
  double v = 0.0;
  for (int i = 0; i < t.size(); ++i) v = std::max({v, b.lo[i] - t[i], t[i] - b.hi[i]});
  return v;
}

bool bounds_valid(const TensionBounds& b, int m) {
  // Whole-vector (vectorised) tests; lo <= hi is false for NaN.
  return b.lo.size() == m && b.hi.size() == m && b.lo.allFinite() && b.hi.allFinite() &&
         (b.lo.array() <= b.hi.array()).all();
}

double bound_tolerance(const TensionBounds& b) {
  // One tolerance for all cables, from the largest bound: for equal bounds on every cable it is
  // the scalar 1e-11 max(1, |t_min|, |t_max|) of a single pair.
  if (b.lo.size() == 0 || b.hi.size() == 0) return 1e-11;
  return 1e-11 * std::max({1.0, b.lo.cwiseAbs().maxCoeff(), b.hi.cwiseAbs().maxCoeff()});
}

namespace {

// Householder QR of A = W^T (m x 6). M > 0 fixes m at compile time so the loops unroll; M = 0
// takes m from f.m.
template <int M>
bool factor_impl(const Mat6M& W, WFactor& f, bool want_null, const Vec6* F, VecM* t0) {
  const int m = M > 0 ? M : f.m;
  for (int k = 0; k < 6; ++k)
    for (int i = 0; i < m; ++i) f.a[k][i] = W(k, i);
  for (int k = 0; k < 6; ++k) {
    double* v = f.a[k];
    double xn2 = 0.0;
    for (int i = k + 1; i < m; ++i) xn2 += v[i] * v[i];
    const double alpha = v[k];
    if (xn2 == 0.0) {
      f.tau[k] = 0.0;
      f.rdiag[k] = alpha;
      continue;
    }
    const double beta = -std::copysign(std::sqrt(alpha * alpha + xn2), alpha);
    f.tau[k] = (beta - alpha) / beta;
    const double scale = 1.0 / (alpha - beta);
    for (int i = k + 1; i < m; ++i) v[i] *= scale;
    v[k] = beta;
    f.rdiag[k] = beta;
    for (int j = k + 1; j < 6; ++j) {
      double* c = f.a[j];
      double w = c[k];
      for (int i = k + 1; i < m; ++i) w += v[i] * c[i];
      w *= f.tau[k];
      c[k] -= w;
      for (int i = k + 1; i < m; ++i) c[i] -= w * v[i];
    }
  }
  double dmax = 0.0, dmin = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 6; ++k) {
    dmax = std::max(dmax, std::abs(f.rdiag[k]));
    dmin = std::min(dmin, std::abs(f.rdiag[k]));
  }
  // Without pivoting, |R_kk| still bounds the conditioning from below: a rank-deficient W
  // always shows a (numerically) zero diagonal entry.
  f.full_rank = dmax > 0.0 && std::isfinite(dmax) && dmin > 1e-9 * dmax;
  if (!f.full_rank) return false;
  if (F == nullptr) t0 = nullptr;
  const int nv = (want_null ? f.r : 0) + (t0 != nullptr ? 1 : 0);
  if (nv == 0) return true;
  // Columns of Q [y; 0] (t0, with y = R^-T F) and Q [0; I_r] (N), reflected together so the
  // independent dot products overlap (this step is latency-bound at this size).
  constexpr int kCap = (M > 0 ? M - 6 : kMaxCables - 6) + 1;
  double x[kCap][kMaxCables] = {};
  int c0 = 0;
  if (t0 != nullptr) {
    for (int k = 0; k < 6; ++k) {  // forward substitution with R^T (lower triangular)
      double s = (*F)[k];
      for (int j = 0; j < k; ++j) s -= f.a[k][j] * x[0][j];
      x[0][k] = s / f.a[k][k];
    }
    c0 = 1;
  }
  for (int j = 0; j + c0 < nv; ++j) x[j + c0][6 + j] = 1.0;
  for (int k = 5; k >= 0; --k) {
    const double* v = f.a[k];
    const double tk = f.tau[k];
    for (int c = 0; c < nv; ++c) {
      double w = x[c][k];
      for (int i = k + 1; i < m; ++i) w += v[i] * x[c][i];
      w *= tk;
      x[c][k] -= w;
      for (int i = k + 1; i < m; ++i) x[c][i] -= w * v[i];
    }
  }
  if (t0 != nullptr) {
    t0->resize(m);
    for (int i = 0; i < m; ++i) (*t0)[i] = x[0][i];
  }
  if (want_null) {
    f.N.resize(m, f.r);
    for (int j = 0; j < f.r; ++j)
      for (int i = 0; i < m; ++i) f.N(i, j) = x[j + c0][i];
  }
  return true;
}

// The m = 8 null space by Gauss-Jordan elimination on [W | F] (6 x 9) with column pivoting.
// Pivoting picks, row by row, the cable with the largest remaining entry, so the 6 basic cables
// (the block B of W = [B C] after the permutation P) are well conditioned even where a fixed
// 6 x 6 block of W is singular. Eliminating above and below each pivot leaves [I | B^-1 C |
// B^-1 F], so with s = P t:
//   null(W) = P^T [-B^-1 C; I_2],   W P^T [B^-1 F; 0] = F.
// The pivots are those of the LU of W^T with row pivoting, so the rank test is the QR path's
// on them. Gauss-Jordan does ~200 multiply-adds against the LU's ~150 plus two triangular
// solves, but its 6 steps are the only dependency chain (each row update is independent), so it
// is the faster one at this size; the Householder route costs ~700.
//
// Two orders. The search finds the pivots; its data-dependent column swaps keep the rows in
// memory and serialise the steps. Along a path W changes little between calls, so the fast way
// reuses the previous call's column order with no search, every index a constant, and only
// checks it: each pivot must be at least kPivotThreshold times the largest entry left in its
// row (threshold partial pivoting, Duff, Erisman & Reid, "Direct Methods for Sparse Matrices",
// 1986, §5.4). That bounds the growth per step by 1 + 1 / kPivotThreshold instead of 2: 11^5 at
// worst over the steps, still ~1e-11 relative to |W| in double precision. If the check fails
// the search runs instead.
constexpr double kPivotThreshold = 0.1;

// Same rank test as the QR path: a rank-deficient W shows a (numerically) zero pivot.
bool pivots_ok(double dmin, double dmax) { return std::isfinite(dmax) && dmin > 1e-9 * dmax; }

// a[k] = row k of [W P^T | F]; on success a[k][6], a[k][7], a[k][8] = row k of B^-1 C, B^-1 F.
template <bool kSearch>
bool gauss_jordan_m8(const Mat6M& W, const Vec6& F, int order[8], double a[6][9]) {
  if (kSearch)
    for (int j = 0; j < 8; ++j) order[j] = j;
  for (int j = 0; j < 8; ++j) {
    const double* w = W.data() + 6 * order[j];  // column order[j] of W
    for (int k = 0; k < 6; ++k) a[k][j] = w[k];
  }
  for (int k = 0; k < 6; ++k) a[k][8] = F[k];
  bool ok = true;
  double dmax = 0.0, dmin = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 6; ++k) {
    double* ak = a[k];
    if (kSearch) {
      int p = k;
      double best = std::abs(ak[k]);
      for (int j = k + 1; j < 8; ++j) {
        const double v = std::abs(ak[j]);
        p = v > best ? j : p;
        best = v > best ? v : best;
      }
      if (best == 0.0) return false;
      for (int i = 0; i < 6; ++i) std::swap(a[i][p], a[i][k]);
      std::swap(order[p], order[k]);
    } else {
      double rmax = 0.0;
      for (int j = k + 1; j < 8; ++j) rmax = std::max(rmax, std::abs(ak[j]));
      ok &= std::abs(ak[k]) >= kPivotThreshold * rmax;
    }
    const double piv = std::abs(ak[k]);
    dmax = std::max(dmax, piv);
    dmin = std::min(dmin, piv);
    const double inv = 1.0 / ak[k];
    for (int j = k + 1; j < 9; ++j) ak[j] *= inv;
    for (int i = 0; i < 6; ++i) {
      if (i == k) continue;
      const double l = a[i][k];
      for (int j = k + 1; j < 9; ++j) a[i][j] -= l * ak[j];
    }
  }
  return ok && pivots_ok(dmin, dmax);
}

bool null_space_m8_impl(const Mat6M& W, const Vec6* F, int order[8], MatMM& N, VecM* t0) {
  constexpr int m = 8;
  const bool want_t0 = F != nullptr && t0 != nullptr;
  const Vec6 rhs = want_t0 ? *F : Vec6::Zero();
  double a[6][9];
  if (!gauss_jordan_m8<false>(W, rhs, order, a) && !gauss_jordan_m8<true>(W, rhs, order, a))
    return false;
  // Orthonormalise k0 = [-c0; 1; 0], k1 = [-c1; 0; 1] (c_j = column 6 + j of B^-1 C, pivoted
  // order) by Gram-Schmidt. Their Gram matrix I_2 + C^T C has both eigenvalues >= 1, so the
  // two are never close to parallel and one pass is enough: the dots g00 and g01 are
  // independent, and u = k1 - (g01 / g00) k0 is normalised by its own computed norm.
  double g00 = 1.0, g01 = 0.0;
  for (int k = 0; k < 6; ++k) {
    g00 += a[k][6] * a[k][6];
    g01 += a[k][6] * a[k][7];
  }
  const double r = g01 / g00;
  double u[m];
  for (int k = 0; k < 6; ++k) u[k] = r * a[k][6] - a[k][7];  // -c1 + r c0
  u[6] = -r, u[7] = 1.0;
  double uu = 0.0;
  for (int i = 0; i < m; ++i) uu += u[i] * u[i];
  const double i0 = 1.0 / std::sqrt(g00), i1 = 1.0 / std::sqrt(uu);
  double n0[m], n1[m];
  for (int k = 0; k < 6; ++k) n0[k] = -a[k][6] * i0;
  n0[6] = i0, n0[7] = 0.0;
  for (int i = 0; i < m; ++i) n1[i] = u[i] * i1;
  N.resize(m, 2);
  for (int k = 0; k < m; ++k) {
    N(order[k], 0) = n0[k];
    N(order[k], 1) = n1[k];
  }
  if (!want_t0) return true;
  // W^+ F = s - N N^T s with s = [B^-1 F; 0]: the part of s orthogonal to null(W).
  double c0 = 0.0, c1 = 0.0;
  for (int k = 0; k < 6; ++k) {
    c0 += n0[k] * a[k][8];
    c1 += n1[k] * a[k][8];
  }
  t0->resize(m);
  for (int k = 0; k < 6; ++k) (*t0)[order[k]] = a[k][8] - c0 * n0[k] - c1 * n1[k];
  for (int k = 6; k < m; ++k) (*t0)[order[k]] = -c0 * n0[k] - c1 * n1[k];
  return true;
}

template <int M>
void min_norm_impl(const WFactor& f, const Vec6& F, VecM& t0) {
  // W = [R^T 0] Q^T, so W t = F with minimum |t| is t = Q [R^-T F; 0].
  const int m = M > 0 ? M : f.m;
  double x[kMaxCables] = {};
  for (int k = 0; k < 6; ++k) {  // forward substitution with R^T (lower triangular)
    double s = F[k];
    for (int j = 0; j < k; ++j) s -= f.a[k][j] * x[j];
    x[k] = s / f.a[k][k];
  }
  for (int k = 5; k >= 0; --k) {
    const double* v = f.a[k];
    double w = x[k];
    for (int i = k + 1; i < m; ++i) w += v[i] * x[i];
    w *= f.tau[k];
    x[k] -= w;
    for (int i = k + 1; i < m; ++i) x[i] -= w * v[i];
  }
  t0.resize(m);
  for (int i = 0; i < m; ++i) t0[i] = x[i];
}

}  // namespace

bool factor_w(const Mat6M& W, WFactor& f, bool want_null, const Vec6* F, VecM* t0) {
  const int m = static_cast<int>(W.cols());
  f.m = m;
  f.r = m - 6;
  f.full_rank = false;
  if (m < 6) return false;
  switch (m) {
    case 6:
      return factor_impl<6>(W, f, want_null, F, t0);
    case 7:
      return factor_impl<7>(W, f, want_null, F, t0);
    case 8:
      return factor_impl<8>(W, f, want_null, F, t0);
    default:
      return factor_impl<0>(W, f, want_null, F, t0);
  }
}

bool null_space_m8(const Mat6M& W, WFactor& f, const Vec6* F, VecM* t0) {
  f.m = static_cast<int>(W.cols());
  f.r = f.m - 6;
  f.full_rank = f.m == 8 && null_space_m8_impl(W, F, f.pivot_order, f.N, t0);
  return f.full_rank;
}

void min_norm_solution(const WFactor& f, const Vec6& F, VecM& t0) {
  switch (f.m) {
    case 6:
      return min_norm_impl<6>(f, F, t0);
    case 7:
      return min_norm_impl<7>(f, F, t0);
    case 8:
      return min_norm_impl<8>(f, F, t0);
    default:
      return min_norm_impl<0>(f, F, t0);
  }
}

bool td_check_inputs(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t, TdResult& res,
                     double& tol) {
  if (!check_inputs(W, b, t, res, tol)) return false;
  if (!inputs_finite(W, F)) {
    res.status = TdStatus::InvalidInput;
    return false;
  }
  return true;
}

bool td_prepare_min_norm(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t,
                         TdResult& res, double& tol, WFactor& f) {
  res = TdResult{};
  if (!td_check_inputs(W, F, b, t, res, tol)) return false;
  if (!factor_w(W, f, false, &F, nullptr)) {
    res.status = TdStatus::Degenerate;
    finish(W, F, b, t, res);
    return false;
  }
  return true;
}

bool td_prepare(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t, TdResult& res,
                double& tol, WFactor& f, VecM& t0, TdWorkspace* ws) {
  res = TdResult{};
  if (ws != nullptr) ws->valid = false;
  if (!td_check_inputs(W, F, b, t, res, tol)) return false;
  const bool ok = W.cols() == 8 ? null_space_m8(W, f, &F, &t0) : factor_w(W, f, true, &F, &t0);
  if (!ok) {
    res.status = TdStatus::Degenerate;
    finish(W, F, b, t, res);
    return false;
  }
  if (ws != nullptr) {
    ws->W = W;
    ws->valid = true;
  }
  return true;
}

void td_finish(const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t, TdResult& res) {
  finish(W, F, b, t, res);
}

TdStatus nearest_feasible(const WFactor& f, const TensionBounds& b, double tol, const VecM& base,
                          VecM& t, int& iterations, int* active, bool compromise, bool polygon) {
  return solve_null_space(polygon, f, b, tol, base, t, iterations, active, compromise);
}

}  // namespace detail

namespace {

TdResult guard_impl(const Mat6M& W, const TensionBounds& b, VecM& t, TdWorkspace* ws) {
  TdResult res;
  const int m = static_cast<int>(W.cols());
  const bool t_ok = t.size() == m && all_finite(t);
  const VecM t_in = t;
  double tol = 0.0;
  if (!check_inputs(W, b, t, res, tol)) return res;
  if (!t_ok || !inputs_finite(W, Vec6::Zero())) {
    res.status = TdStatus::InvalidInput;
    return res;
  }
  detail::WFactor f_local;
  detail::WFactor& f = ws != nullptr ? ws->f : f_local;
  // The distribution of the same step has factored this W already (only a bitwise equal W).
  const bool reuse = ws != nullptr && ws->valid && ws->W.cols() == m && ws->W == W;
  if (!reuse && ws != nullptr) ws->valid = false;
  if (!reuse && !(m == 8 ? detail::null_space_m8(W, f) : detail::factor_w(W, f, true))) {
    t = t_in;  // nothing can be shifted; leave the controller's tensions as they were
    res.status = TdStatus::Degenerate;
    res.bound_violation_N = std::max(0.0, detail::max_violation(t, b));
    return res;
  }
  // Same geometry as the exact method with the base point t_in instead of W^+ F: the shift
  // dt = N lambda has |dt| = |lambda|, so the answer is the feasible lambda nearest the origin.
  if (!reuse && ws != nullptr) {
    ws->W = W;
    ws->valid = true;
  }
  res.status = solve_null_space(true, f, b, tol, t_in, t, res.iterations,
                                ws != nullptr ? ws->guard_active : nullptr, true);
  if (!all_finite(t)) {
    t = t_in;
    res.status = TdStatus::Degenerate;
  }
  res.residual_N = (W * (t - t_in)).norm();
  res.bound_violation_N = std::max(0.0, detail::max_violation(t, b));
  return res;
}

}  // namespace

TdResult guard_tensions(const Mat6M& W, const TensionBounds& bounds, VecM& t) {
  return guard_impl(W, bounds, t, nullptr);
}

TdResult guard_tensions(const Mat6M& W, const TensionBounds& bounds, VecM& t, TdWorkspace& ws) {
  return guard_impl(W, bounds, t, &ws);
}

double tension_slack(const Mat6M& W, const Vec6& F, const TensionBounds& bounds) {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  if (!detail::bounds_valid(bounds, static_cast<int>(W.cols())) || !inputs_finite(W, F))
    return kNone;
  detail::WFactor f;
  VecM t0;
  if (!detail::factor_w(W, f, true, &F, &t0) || f.r > 4) return kNone;
  Vec6 lam;
  return detail::max_uniform_slack(t0, f.N, f.r, bounds, lam);
}

const char* to_string(TdStatus status) {
  switch (status) {
    case TdStatus::Optimal:
      return "optimal";
    case TdStatus::Feasible:
      return "feasible";
    case TdStatus::Infeasible:
      return "infeasible";
    case TdStatus::Degenerate:
      return "degenerate";
    case TdStatus::InvalidInput:
      return "invalid_input";
    case TdStatus::NotConverged:
      return "not_converged";
  }
  return "unknown";
}

namespace detail {
void register_builtin_tension_methods(TensionMethodRegistry& r);  // generated by the build
}

TensionMethodRegistry& tension_method_registry() {
  static TensionMethodRegistry r = make_builtin_registry<TensionMethodEntry>(
      "tension-distribution method", detail::register_builtin_tension_methods);
  return r;
}

}  // namespace cdpr
