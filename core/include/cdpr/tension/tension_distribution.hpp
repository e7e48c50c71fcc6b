// Redundancy resolution (paper III-B, docs/MODEL.md §Tension distribution): the cable tensions t
// (m) within per-cable bounds [lo_i, hi_i] (a TensionBounds, cdpr/model/types.hpp) whose wrench
// W t equals a requested wrench F, minimising |t|_2.
//
// Every method is an entry of the tension-method registry, chosen by its name ("exact",
// "active_set", ...; one file each in core/src/tension/methods/). Every method except
// "reference" is allocation-free (fixed-capacity Eigen types, no std::vector)
// and never throws, so the controllers may call it inside the control loop. Bad input (rank-
// deficient W, NaN/inf, lo_i > hi_i, bounds not of size m) is a status with defined tensions, never
// NaN.
#pragma once

#include <string>

#include "cdpr/model/types.hpp"
#include "cdpr/registry/registry.hpp"

namespace cdpr {

enum class TdStatus {
  Optimal,       ///< W t = F, bounds hold, |t|_2 minimal
  Feasible,      ///< W t = F, bounds hold, not necessarily minimal (closed-form methods)
  Infeasible,    ///< no t in the bounds gives W t = F; t is the method's best compromise
  Degenerate,    ///< rank(W) < 6 or m < 6: t = lo
  InvalidInput,  ///< non-finite W, F, t or bounds, lo_i > hi_i, bounds not of size m: t = lo or 0
  NotConverged,  ///< iteration cap hit (should not happen); t = the last iterate, bounds clipped
};

struct TdResult {
  TdStatus status = TdStatus::InvalidInput;
  double residual_N = 0.0;         ///< |W t - F|_2 of the returned t
  int iterations = 0;              ///< method-specific (active-set changes, Ceres iterations...)
  double bound_violation_N = 0.0;  ///< max_i of (lo_i - t_i, t_i - hi_i, 0) of the returned t
};

/// True for Optimal and Feasible: the returned t satisfies W t = F within the bounds.
inline bool td_success(TdStatus s) { return s == TdStatus::Optimal || s == TdStatus::Feasible; }

/// Tension guard: replace t by t + dt with W dt = 0 and |dt|_2 minimal such that
/// lo <= t + dt <= hi (m = 8: exact polygon; other m: active set). Infeasible: t + dt is
/// the null-space shift of minimum max-violation (m <= 9) and bound_violation_N says by how much.
/// residual_N is |W dt|, the change of the wrench (rounding only).
TdResult guard_tensions(const Mat6M& W, const TensionBounds& bounds, VecM& t);

/// Largest s such that W t = F has a solution with lo + s <= t <= hi - s (N); negative:
/// the least possible max bound violation. The "minimum slack" margin of the workspace analysis.
/// Exact (vertex enumeration in the (m-5)-D space of (null-space coordinates, s)); m <= 10.
/// Returns -infinity for degenerate or invalid input. Allocation-free.
double tension_slack(const Mat6M& W, const Vec6& F, const TensionBounds& bounds);

const char* to_string(TdStatus status);

/// One tension-distribution method as the controllers call it: W (6 x m) the structure matrix
/// (W = -J^T), F the requested wrench, t resized to m. Infeasible: "exact" and "active_set"
/// return a t with W t = F that violates the bounds as little as possible ("exact": minimum
/// max-violation; "active_set": its last dual iterate, see tension_active_set.cpp); the closed
/// forms return their unclipped t; "reference" returns tensions within the bounds with W t != F
/// (residual_N says how far).
using TdSolveFn = TdResult (*)(const Mat6M& W, const Vec6& F, const TensionBounds& bounds, VecM& t);
struct TdWorkspace;  // below
/// The same with the caller's TdWorkspace (same answers up to rounding, see TdWorkspace).
using TdSolveWsFn = TdResult (*)(const Mat6M& W, const Vec6& F, const TensionBounds& bounds,
                                 VecM& t, TdWorkspace& ws);

/// Tension-method registry entry. Each built-in is one file in core/src/tension/methods/ with its
/// own solve function, built from the shared pieces of namespace detail below.
struct TensionMethodEntry : EntryInfo {
  TdSolveFn solve = nullptr;
  TdSolveWsFn solve_ws = nullptr;  ///< optional: `solve` with a workspace (reuse, warm start)
  bool realtime = true;            ///< allocation-free and bounded: usable inside a control step
};
using TensionMethodRegistry = Registry<TensionMethodEntry>;
TensionMethodRegistry& tension_method_registry();
/// The method registered as `name`; throws ConfigError listing the choices for an unknown one.
/// Look it up once and keep its solve pointer: the lookup is a string search, the call is not.
inline const TensionMethodEntry& tension_method(const std::string& name) {
  return tension_method_registry().at(name);
}

namespace detail {

/// Fixed-size factorisation of W^T = Q [R; 0] (Householder, m x 6), shared by all methods.
/// Gives the minimum-norm solution t0 = W^+ F and an orthonormal null-space basis N (m x r).
struct WFactor {
  int m = 0;
  int r = 0;  ///< m - 6
  bool full_rank = false;
  /// a[k] = column k of W^T (row k of W), overwritten by R (on and above the diagonal) and the
  /// Householder vectors (below it); contiguous rows so the reflections are plain dot products.
  double a[6][kMaxCables];
  double tau[6];    ///< Householder coefficients
  double rdiag[6];  ///< diagonal of R
  MatMM N;          ///< m x r orthonormal basis of null(W)
  /// null_space_m8: the pivot order of the last elimination, tried first on the next W (kept
  /// across calls; any permutation of 0..7 is valid).
  int pivot_order[8] = {0, 1, 2, 3, 4, 5, 6, 7};
};

/// Returns false (and f.full_rank = false) if W is not 6 x m with m in [6, kMaxCables] of
/// rank 6. `want_null` also builds N; a non-null `F` also gives *t0 = W^+ F (same pass).
bool factor_w(const Mat6M& W, WFactor& f, bool want_null, const Vec6* F = nullptr,
              VecM* t0 = nullptr);
/// m = 8 only: N (8 x 2, orthonormal) and, with F and t0, t0 = W^+ F by Gauss-Jordan
/// elimination of [W | F] with column pivoting (cheaper than factor_w; the QR members a, tau, rdiag
/// of `f` are not set, so min_norm_solution must not be called on it). False if W is not 6 x 8 of
/// rank 6.
bool null_space_m8(const Mat6M& W, WFactor& f, const Vec6* F = nullptr, VecM* t0 = nullptr);
/// t0 = W^+ F (m).
void min_norm_solution(const WFactor& f, const Vec6& F, VecM& t0);

/// Sine of the angle below which nearest_in_polygon treats two strips as parallel.
inline constexpr double kPolygonParallel = 1e-9;

/// Point of {lambda : lo <= base + N lambda <= hi} nearest the origin, for r = 2 (exact,
/// no iteration). Returns false if the polygon is empty (lambda untouched). `active` (optional,
/// 2 entries): on entry the active constraints of a previous call as a warm start (-1: none;
/// constraint 2 i: t_i >= lo_i, 2 i + 1: t_i <= hi_i), on return those of this answer
/// (-1 where the optimum has fewer). The warm start is used only if it passes the optimality
/// test, so the answer is the same with or without it, up to rounding.
bool nearest_in_polygon(const VecM& base, const MatMM& N, const TensionBounds& bounds,
                        Eigen::Vector2d& lambda, int* active = nullptr);
/// The same with the caller's tol = bound_tolerance(bounds), so the distribution, which has it
/// from its input check, does not compute it again.
bool nearest_in_polygon(const VecM& base, const MatMM& N, const TensionBounds& bounds, double tol,
                        Eigen::Vector2d& lambda, int* active);
/// The same for any r in [1, 6] by the Goldfarb-Idnani dual active-set method. On failure
/// (infeasible or iteration cap) lambda is the last iterate. `iterations` counts steps.
enum class QpOutcome { Optimal, Infeasible, IterationLimit };
QpOutcome nearest_active_set(const VecM& base, const MatMM& N, int r, const TensionBounds& bounds,
                             Vec6& lambda, int& iterations);
/// max over lambda of min_i min(base_i + N_i lambda - lo_i, hi_i - base_i - N_i lambda), exact
/// for r in [1, 4] (enumerates the vertices of the (r+1)-D LP); lambda = the maximiser.
double max_uniform_slack(const VecM& base, const MatMM& N, int r, const TensionBounds& bounds,
                         Vec6& lambda);

TdResult reference_solve(const Mat6M& W, const Vec6& F, const TensionBounds& bounds, VecM& t);

/// Small dense linear program: maximise c . x subject to A x <= b, x in R^n (n <= kLpMaxVars,
/// K <= kLpMaxRows rows), by the primal active-set (simplex) method with Bland's rule, from a
/// feasible x (tension_lp.cpp). Exact: the answer is a vertex (or, for a tied optimum, a point
/// of the optimal face) computed by finitely many pivots, not an approximation.
inline constexpr int kLpMaxVars = kMaxCables - 5;  ///< r + 1
inline constexpr int kLpMaxRows = 3 * kMaxCables;
struct SmallLp {
  int n = 0, K = 0;
  double A[kLpMaxRows][kLpMaxVars];
  double b[kLpMaxRows];
  double c[kLpMaxVars];
};
enum class LpOutcome { Optimal, Unbounded, IterationLimit };
/// `x` (n entries): on entry a feasible point, on return the optimum. `unique`: the optimum is a
/// vertex with n tight rows and all multipliers > 0, so no other point attains it.
LpOutcome small_lp_max(const SmallLp& lp, double* x, bool& unique, int& iterations);

/// max over lambda (r entries) of the smallest slack min_i min(t_i - lo_i, hi_i - t_i),
/// t = base + N lambda, by small_lp_max (any r in [1, kMaxCables - 6]; the same value as
/// max_uniform_slack). Returns the slack (negative: the least possible max violation);
/// `unique` as for small_lp_max.
double max_margin_lp(const VecM& base, const MatMM& N, int r, const TensionBounds& bounds,
                     Vec6& lambda, bool& unique, int& iterations);

// The pieces the methods in core/src/tension/methods/ are made of. Each returns false with res
// and t final (res.status InvalidInput or Degenerate, t = lo or 0) for input it cannot solve.

/// Input checks only (non-finite W or F, bounds not of size m, lo_i > hi_i); also gives
/// tol = bound_tolerance(bounds).
bool td_check_inputs(const Mat6M& W, const Vec6& F, const TensionBounds& bounds, VecM& t,
                     TdResult& res, double& tol);
/// td_check_inputs, then f = the factor of W without the null space (the closed forms'
/// minimum-norm solutions, min_norm_solution).
bool td_prepare_min_norm(const Mat6M& W, const Vec6& F, const TensionBounds& bounds, VecM& t,
                         TdResult& res, double& tol, WFactor& f);
/// td_check_inputs, then t0 = W^+ F and f.N the orthonormal null-space basis.
/// With `ws`, f must be ws->f: ws->W and ws->valid then record the factor for the guard.
bool td_prepare(const Mat6M& W, const Vec6& F, const TensionBounds& bounds, VecM& t, TdResult& res,
                double& tol, WFactor& f, VecM& t0, TdWorkspace* ws = nullptr);
/// Fills residual_N and bound_violation_N of the returned t (t = lo if it is not finite).
void td_finish(const Mat6M& W, const Vec6& F, const TensionBounds& bounds, VecM& t, TdResult& res);
/// max_i of (lo_i - t_i, t_i - hi_i), the worst bound violation (negative: all strictly inside).
double max_violation(const VecM& t, const TensionBounds& bounds);
/// The point t = base + N lambda within the bounds with |lambda| minimal: with `polygon`, as the
/// exact method solves it (polygon for r = 2, active set otherwise), else by the active set for
/// every r. Optimal, Infeasible (t = the compromise of least max violation; without
/// `compromise`, t = base) or NotConverged. `active`: the polygon's warm start (nullptr: none).
TdStatus nearest_feasible(const WFactor& f, const TensionBounds& bounds, double tol,
                          const VecM& base, VecM& t, int& iterations, int* active,
                          bool compromise = true, bool polygon = true);
/// The minimum-|t|_2 tensions within the bounds, the "exact" method (core/src/tension/methods/
/// exact.cpp); polygon = false: by the active set for every m, the "active_set" method.
TdResult min_norm_tensions(const Mat6M& W, const Vec6& F, const TensionBounds& bounds, VecM& t,
                           TdWorkspace* ws, bool polygon = true);

/// True if `bounds` has m entries, all finite, with lo_i <= hi_i (the methods' input check).
bool bounds_valid(const TensionBounds& bounds, int m);
/// Feasibility tolerance of the bound checks: 1e-11 max(1, max_i |lo_i|, max_i |hi_i|) (N), well
/// above the rounding of t0 + N lambda, far below anything physical.
double bound_tolerance(const TensionBounds& bounds);

}  // namespace detail

/// State of the tension distribution for a caller that distributes again and again (a
/// controller; never shared between threads): the null space of the last W, so that the tension
/// guard of the same step does not factor W again, and the exact polygon's last active
/// constraints, tried first as a warm start. The answers are those of the calls without it, up
/// to rounding: the factor is reused only for a bitwise equal W, and a warm start is taken only
/// if it passes the optimality (KKT) test of the unique optimum.
struct TdWorkspace {
  detail::WFactor f;
  Mat6M W;                         ///< the W that f belongs to
  bool valid = false;              ///< f holds the null space of W
  int active[2] = {-1, -1};        ///< the distribution's last active constraints
  int guard_active[2] = {-1, -1};  ///< the guard's
  /// "rate_limited" only: the largest change of a cable's tension from one call to the next
  /// (N, > 0; a configuration, not cleared), and the tensions the last call returned.
  double rate_limit_N = 50.0;
  VecM t_prev;
  bool has_prev = false;  ///< t_prev holds a successful previous answer
  /// "rate_limited" only: the calls with previous tensions whose limit no distribution could
  /// meet, answered without it (counted over the workspace's life; clear() keeps it).
  long rate_limit_dropped = 0;
  void clear() {
    valid = false;
    has_prev = false;
    active[0] = active[1] = guard_active[0] = guard_active[1] = -1;
  }
};

/// guard_tensions with a workspace (see TdWorkspace).
TdResult guard_tensions(const Mat6M& W, const TensionBounds& bounds, VecM& t, TdWorkspace& ws);

}  // namespace cdpr
