#include "cdpr/dynamics/catenary.hpp"

#include <algorithm>
#include <cmath>

namespace cdpr {

const char* to_string(CatenaryStatus status) {
  switch (status) {
    case CatenaryStatus::Ok:
      return "ok";
    case CatenaryStatus::NoSolution:
      return "no_solution";
    case CatenaryStatus::NotConverged:
      return "not_converged";
    case CatenaryStatus::InvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kLn2 = 0.69314718055994530942;
// The iterations a warm start gets before the cold start takes over (with the rest of
// kCatenaryMaxIterations).
constexpr int kWarmIterations = 10;
// The largest relative size of the final Newton step taken without a new evaluation.
constexpr double kPolish = 1e-4;

inline bool finite(double a) { return std::isfinite(a); }

// |(a, b)|: std::hypot only where the squares would overflow or underflow (it is several times
// slower than the square root).
inline double norm2(double a, double b) {
  const double s = a * a + b * b;
  return s > 1e-300 && s < 1e300 ? std::sqrt(s) : std::hypot(a, b);
}

// asinh(u) / u and asinh(u) / u - 1 for u >= 0; the Taylor series below 1e-2 (its first omitted
// term is below 1e-16 of the sum there), so that neither loses digits for small u.
inline void asinhc(double u, double& f, double& f_m1) {
  if (u < 1e-2) {
    const double u2 = u * u;
    f_m1 = u2 * (-1.0 / 6.0 + u2 * (3.0 / 40.0 + u2 * (-5.0 / 112.0 + u2 * (35.0 / 1152.0))));
    f = 1.0 + f_m1;
  } else {
    f = std::asinh(u) / u;
    f_m1 = f - 1.0;
  }
}

// asinh(num / den) for num >= 0, den > 0, also where num / den would overflow.
inline double asinh_ratio(double num, double den) {
  if (num < 1e150 * den) return std::asinh(num / den);
  return kLn2 + std::log(num) - std::log(den);
}

// asinh(y) - y / sqrt(1 + y^2) for y >= 0, given a = asinh(y) and c = y / sqrt(1 + y^2): the
// Taylor series y^3 / 3 - 3 y^5 / 10 + 15 y^7 / 56 - 35 y^9 / 144 below 1e-2.
inline double asinh_minus_tangent(double y, double a, double c) {
  if (y < 1e-2) {
    const double y2 = y * y;
    return y * y2 * (1.0 / 3.0 + y2 * (-3.0 / 10.0 + y2 * (15.0 / 56.0 - y2 * (35.0 / 144.0))));
  }
  return a - c;
}

// sinh(lam) / lam - 1 and its derivative for lam >= 0 (series below 1e-2).
inline void sinhc_m1(double lam, double& f, double& df) {
  if (lam < 1e-2) {
    const double l2 = lam * lam;
    f = l2 * (1.0 / 6.0 + l2 * (1.0 / 120.0 + l2 * (1.0 / 5040.0 + l2 / 362880.0)));
    df = lam * (1.0 / 3.0 + l2 * (1.0 / 30.0 + l2 * (1.0 / 840.0 + l2 / 45360.0)));
  } else {
    const double s = std::sinh(lam), c = std::cosh(lam);
    f = s / lam - 1.0;
    df = (lam * c - s) / (lam * lam);
  }
}

// The endpoint map and its partials (catenary.hpp, docs/MODEL.md §Elastic catenary). With
// V_A = V + w l and, when V and V_A have the same sign, q = (V_A + V) / (V_A t_B + V t_A):
//   z_cat = (t_A - t_B) / w = l (V + V_A) / (t_A + t_B)
//   x_cat = (H / w) [asinh(V_A / H) - asinh(V / H)] = (H / w) asinh(w l q)   (same sign)
//         = (H / w) [asinh(V_A / H) + asinh(-V / H)]                         (V < 0 < V_A)
// (asinh a - asinh b = asinh(a sqrt(1 + b^2) - b sqrt(1 + a^2)), and that argument is w l q,
// a product of sums that cannot cancel; q = 1 / t at w l = 0 = V.) The partials:
//   dx_cat/dV = dz_cat/dH = -H l (V + V_A) / (t_A t_B (t_A + t_B)) = -H z_cat / (t_A t_B)
//   dz_cat/dV = (V_A / t_A - V / t_B) / w
//             = H^2 l q / (t_A t_B)                                         (same sign)
//   dx_cat/dH = x_cat / H - dz_cat/dV
//             = l q [asinh(u) / u - 1 + (H^2 (V_A^2 + V^2) + V_A^2 V^2) / (tt (tt + H^2))]
//               with u = w l q, tt = t_A t_B                                (same sign)
//             = [g(V_A / H) + g(-V / H)] / w, g(y) = asinh y - y / sqrt(1 + y^2)  (V < 0 < V_A)
//   dx_cat/dl = H / t_A, dz_cat/dl = V_A / t_A.
// The elastic parts add H l / EA to x and (V l + w l^2 / 2) / EA to z.
CatenaryEndpoint endpoint(double H, double V, double l, double w, double inv_EA) {
  CatenaryEndpoint e;
  const double VA = V + w * l, H2 = H * H;
  const double tB = std::sqrt(H2 + V * V), tA = std::sqrt(H2 + VA * VA), tsum = tA + tB;
  const double tt = tA * tB, inv_tt = 1.0 / tt;  // inv_tt is used only where tt > 0
  e.t_A_N = tA;
  e.t_B_N = tB;
  double xc = 0.0, zc = 0.0, R = 0.0, P = 0.0, Q = 0.0;
  if (tsum > 0.0) {
    zc = l * (V + VA) / tsum;
    if (tt > 0.0) P = -H * zc * inv_tt;
    if (V >= 0.0 || VA <= 0.0) {
      // Same signs: neither sum cancels. Both zero only if w l = 0 = V, where q = 1 / t.
      const double den = VA * tB + V * tA;
      const double q = den != 0.0 ? (V + VA) / den : 1.0 / tB;
      if (finite(q)) {
        double f, f_m1;
        asinhc(w * l * q, f, f_m1);
        xc = H * l * q * f;
        if (tt > 0.0) {
          const double lq = l * q;
          R = lq * (f_m1 + (H2 * (VA * VA + V * V) + VA * VA * V * V) * inv_tt / (tt + H2));
          Q = H2 * lq * inv_tt;
        }
      } else {  // H = V = 0 < w l: hanging straight down from A with no tension at B
        R = kInf;
      }
    } else if (H > 0.0) {  // V < 0 < V_A, so w > 0: a low point between the ends
      const double inv_w = 1.0 / w, inv_H = 1.0 / H;
      const double aA = asinh_ratio(VA, H), aB = asinh_ratio(-V, H);
      const double cA = VA * tB * inv_tt, cB = -V * tA * inv_tt;  // VA / tA, -V / tB
      xc = H * (aA + aB) * inv_w;
      R = (asinh_minus_tangent(VA * inv_H, aA, cA) + asinh_minus_tangent(-V * inv_H, aB, cB)) *
          inv_w;
      Q = (cA + cB) * inv_w;
    } else {  // vertical, with a loop below the lower end
      R = kInf;
      Q = 2.0 / w;
    }
  }
  e.x_m = H * l * inv_EA + xc;
  e.z_m = (V * l + 0.5 * w * l * l) * inv_EA + zc;
  e.dx_dH = l * inv_EA + R;
  e.dx_dV = P;
  e.dz_dH = P;
  e.dz_dV = l * inv_EA + Q;
  const double inv_tA = tt > 0.0 ? tB * inv_tt : (tA > 0.0 ? 1.0 / tA : 0.0);
  e.dx_dl = H * inv_EA + H * inv_tA;
  e.dz_dl = VA * inv_EA + VA * inv_tA;
  return e;
}

inline double max_abs(double a, double b) { return std::max(std::abs(a), std::abs(b)); }

// Newton on (H, V) at fixed l from (H, V), H > 0. The residual r = (x - x_A, z - z_A) is the
// gradient of the convex potential Pi(H, V) = int_0^l (T + T^2 / (2 EA)) ds - H x_A - V z_A
// (T(s) = |(H, V + w s)|; the complementary energy), and J, its Hessian, is symmetric positive
// definite. So the line search minimises Pi along the Newton step d: with g(a) = r(a) . d, which
// increases from g(0) = -r^T J^-1 r < 0, the full step is taken when the trapezoidal estimate of
// the change of Pi, a (g(0) + g(a)) / 2, is at most 1e-4 a g(0); otherwise g changes sign in
// (0, a) and regula falsi finds a near the minimum along d. (Pi itself is never formed: near the
// solution its changes are below its rounding.) This matters where z(V) has a near-kink, a heavy
// cable close to vertical whose low point passes B: Newton overshoots there by orders of
// magnitude, and halving the step would crawl.
// H is kept above a tenth of its value per step. Ok when max |r| <= tol within max_it steps.
//
// With `align` (a warm start), a start whose chord points more than ~0.5 degrees away from A's
// is first turned by that angle (the mean force (H, V + w l / 2) turned with it): Newton in
// (H, V) reads a large rotation of a taut, stiff cable as a huge change of stretch.
CatenaryStatus newton_length(double x_A, double z_A, double l, double w, double inv_EA, double tol,
                             int max_it, bool align, double& H, double& V, int& iterations) {
  CatenaryEndpoint e = endpoint(H, V, l, w, inv_EA);
  double rx = e.x_m - x_A, rz = e.z_m - z_A;
  if (!finite(rx) || !finite(rz)) return CatenaryStatus::NotConverged;
  if (align) {
    const double n = norm2(e.x_m, e.z_m) * norm2(x_A, z_A);
    const double cos_t = (e.x_m * x_A + e.z_m * z_A) / n, sin_t = (e.x_m * z_A - e.z_m * x_A) / n;
    const double Fz = V + 0.5 * w * l;
    const double Hr = H * cos_t - Fz * sin_t, Vr = H * sin_t + Fz * cos_t - 0.5 * w * l;
    if (n > 0.0 && std::abs(sin_t) + (1.0 - cos_t) > 1e-2 && Hr > 0.0 && finite(Vr)) {
      const CatenaryEndpoint er = endpoint(Hr, Vr, l, w, inv_EA);
      if (finite(er.x_m) && finite(er.z_m)) {
        H = Hr;
        V = Vr;
        e = er;
        rx = e.x_m - x_A;
        rz = e.z_m - z_A;
      }
    }
  }
  for (int it = 0;; ++it) {
    const double inv_det = 1.0 / (e.dx_dH * e.dz_dV - e.dx_dV * e.dz_dH);
    double dH = (e.dx_dV * rz - e.dz_dV * rx) * inv_det;
    double dV = (e.dz_dH * rx - e.dx_dH * rz) * inv_det;
    const bool step_ok = finite(dH) && finite(dV);
    if (max_abs(rx, rz) <= tol) {
      // The last Newton step, taken unchecked if it is small: it leaves a residual of second
      // order in it, and where the map is ill-conditioned (a taut, stiff cable) a residual at the
      // tolerance still leaves (H, V) that far from the solution.
      if (step_ok && std::abs(dH) <= kPolish * H && std::abs(dV) <= kPolish * (H + std::abs(V))) {
        H += dH;
        V += dV;
      }
      return CatenaryStatus::Ok;
    }
    if (it == max_it) return CatenaryStatus::NotConverged;
    ++iterations;
    double g0 = rx * dH + rz * dV;
    if (!step_ok || !(g0 < 0.0)) {  // J not numerically positive definite: a diagonal step
      dH = -rx / std::abs(e.dx_dH);
      dV = -rz / std::abs(e.dz_dV);
      g0 = rx * dH + rz * dV;
      if (!finite(g0) || !(g0 < 0.0)) return CatenaryStatus::NotConverged;
    }
    // The line search: the full (or capped) step if it passes; else g changes sign in (0, a),
    // and regula falsi (Illinois) on g finds a step with |g| <= |g(0)| / 2, which passes.
    double a_hi = 1.0;
    if (H + dH < 0.1 * H) a_hi = 0.9 * H / -dH;
    double a_lo = 0.0, g_lo = g0, g_hi = 0.0, alpha = a_hi;
    int side = 0;  // the end moved last (Illinois: when one end moves twice, halve the other's g)
    bool accepted = false, bracketed = false;
    for (int k = 0; k < 40 && !accepted; ++k) {
      const double Hn = H + alpha * dH, Vn = V + alpha * dV;
      const CatenaryEndpoint en = endpoint(Hn, Vn, l, w, inv_EA);
      const double rxn = en.x_m - x_A, rzn = en.z_m - z_A, g = rxn * dH + rzn * dV;
      if (!finite(g)) {  // beyond the representable: shrink toward the current point
        if (bracketed) break;
        a_hi = alpha *= 0.1;
        continue;
      }
      if (g <= (2e-4 - 1.0) * g0 && (!bracketed || std::abs(g) <= -0.5 * g0)) {
        H = Hn;
        V = Vn;
        e = en;
        rx = rxn;
        rz = rzn;
        accepted = true;
      } else {
        if (!bracketed || g > 0.0) {
          if (side == 1) g_lo *= 0.5;
          a_hi = alpha;
          g_hi = g;
          side = 1;
        } else {
          if (side == -1) g_hi *= 0.5;
          a_lo = alpha;
          g_lo = g;
          side = -1;
        }
        bracketed = true;
        alpha = (a_lo * g_hi - a_hi * g_lo) / (g_hi - g_lo);
      }
    }
    if (!accepted) return CatenaryStatus::NotConverged;
  }
}

// Cold start at fixed l (x_A > 0, w > 0): the inextensible catenary of the stretched length
// S = l (1 + T / EA), with the tension T taken as the straight cable's H c / x = w c / (2 lam).
// For an inextensible catenary of span (x, z) and length S, sqrt(S^2 - z^2) = x sinh(lam) / lam
// with lam = w x / (2 H), and V = (w / 2) (z coth lam - S) at B. So solve the
// scalar, increasing G(lam) = x (sinh(lam) / lam - 1) - (S - c)(S + c) / (sqrt(S^2 - z^2) + x)
// by safeguarded Newton in log lam, then H = w' x / (2 lam), V = w' z coth(lam) / 2 - w l / 2 with
// w' = w l / S (the weight per stretched metre).
void cold_start_length(double x, double z, double l, double w, double inv_EA, double& H,
                       double& V) {
  const double c = std::hypot(x, z);
  const double k = 0.5 * w * c * inv_EA;  // S(lam) = l (1 + k / lam)
  // The start: for small lam, G ~ x^2 lam^3 / (6 c) + (c - l) lam - l k (to first order in the
  // stretch), whose root is near the larger of its two-term roots when l > c, the smaller when
  // l < c; for l > c the sag term is Peyrot and Goulois' estimate sqrt(3 (l^2 - z^2) / x^2 - 3),
  // and for a slack cable (sinh(lam) / lam = rho large) lam ~ log(2 rho) + log(log(2 rho)).
  const double elastic = std::cbrt(6.0 * c * l * k / (x * x));
  double lam;
  if (l > c) {
    const double rho2 = (l - z) * (l + z) / (x * x);  // (sinh(lam) / lam)^2
    lam = std::sqrt(3.0 * (rho2 - 1.0));
    const double two_rho = 2.0 * std::sqrt(rho2);
    if (two_rho > 4.0) lam = std::min(lam, std::log(two_rho) + std::log(std::log(two_rho)));
    lam = std::max(lam, elastic);
  } else {
    lam = c > l ? std::min(elastic, l * k / (c - l)) : elastic;
  }
  if (!(lam > 0.0) || !finite(lam)) lam = 1.0;
  constexpr double kMuMin = -460.0, kMuMax = 6.55;  // lam in [1e-200, 700]
  double mu = std::clamp(std::log(lam), kMuMin, kMuMax);
  if (!finite(mu)) mu = 0.0;
  double lo = -kInf, hi = kInf;
  for (int it = 0; it < 60; ++it) {
    lam = std::exp(mu);
    const double S = l * (1.0 + k / lam);
    double f, df;
    sinhc_m1(lam, f, df);
    const double sq = std::sqrt(std::max((S - z) * (S + z), 0.0));
    const double G = x * f - ((l - c) + l * k / lam) * (S + c) / (sq + x);
    if (!finite(G) || G > 0.0)
      hi = mu;
    else if (G < 0.0)
      lo = mu;
    else
      break;
    const double dG = x * df + (sq > 0.0 ? l * k * S / (lam * lam * sq) : 0.0);
    const double step = finite(G) && dG > 0.0 ? -std::clamp(G / (lam * dG), -2.0, 2.0)
                                              : (G > 0.0 || !finite(G) ? -2.0 : 2.0);
    if (std::abs(step) < 1e-12) break;
    double mu_new = mu + step;
    // Newton heads for the root from either side; it can only cross a bound by overshooting.
    if (!(mu_new > lo && mu_new < hi)) mu_new = finite(lo) && finite(hi) ? 0.5 * (lo + hi) : mu;
    mu_new = std::clamp(mu_new, kMuMin, kMuMax);
    if (std::abs(mu_new - mu) < 1e-12) break;
    mu = mu_new;
  }
  lam = std::exp(mu);
  const double S = l * (1.0 + k / lam);
  const double wS = w * l / S;
  H = wS * x / (2.0 * lam);
  V = 0.5 * wS * z / std::tanh(lam) - 0.5 * w * l;
}

inline void invalidate(CatenaryState& state) {
  state.H_N = 0.0;
  state.V_N = 0.0;
  state.valid = false;
}

inline CatenaryStatus accept(CatenaryState& state, double H, double V, double l) {
  state.H_N = H;
  state.V_N = V;
  state.l_m = l;
  state.valid = true;
  return CatenaryStatus::Ok;
}

// Vertical cable at fixed l (H = 0, w > 0): z(V) is piecewise linear and non-decreasing,
//   V >= 0 (straight up to A):     z = l + (V l + w l^2 / 2) / EA
//   -w l <= V <= 0 (a loop below): z = l + (V l + w l^2 / 2) / EA + 2 V / w
//   V <= -w l (straight down):     z = -l + (V l + w l^2 / 2) / EA.
CatenaryStatus vertical_length(double z_A, double l, double w, double inv_EA,
                               CatenaryState& state) {
  const double wl = w * l, elastic0 = 0.5 * wl * l * inv_EA;
  const double Vm = (z_A - l - elastic0) / (l * inv_EA + 2.0 / w);
  if (Vm >= -wl && Vm <= 0.0) return accept(state, 0.0, Vm, l);
  if (inv_EA == 0.0) {
    invalidate(state);
    return CatenaryStatus::NoSolution;
  }
  if (Vm > 0.0) return accept(state, 0.0, std::max((z_A - l) / (l * inv_EA) - 0.5 * wl, 0.0), l);
  return accept(state, 0.0, std::min((z_A + l) / (l * inv_EA) - 0.5 * wl, -wl), l);
}

bool valid_params(const CatenaryParams& p) {
  return p.EA_N > 0.0 && finite(p.weight_N_per_m) && p.weight_N_per_m >= 0.0;
}

// Newton at fixed t_A on (H, V_A) = t_A (cos phi, sin phi) and l, with V = V_A - w l:
//   dr/dphi = J (-V_A, H),  dr/dl = d(x, z)/dl - w J (0, 1)   (J = d(x, z)/d(H, V)).
// A step dphi moves (H, V_A) to (H - dphi V_A, V_A + dphi H) scaled back to length t_A (a turn by
// atan(dphi): the same Newton step to first order, and no trigonometry). Line search on |r|^2
// (Armijo, halving); l stays above a tenth of its value per step, H likewise.
CatenaryStatus newton_tension(double x_A, double z_A, double T, double w, double inv_EA, double tol,
                              int max_it, double& H, double& VA, double& l, int& iterations) {
  CatenaryEndpoint e = endpoint(H, VA - w * l, l, w, inv_EA);
  double rx = e.x_m - x_A, rz = e.z_m - z_A;
  double f = rx * rx + rz * rz;
  if (!finite(f)) return CatenaryStatus::NotConverged;
  auto turn = [T](double h, double va, double dphi, double& h_out, double& va_out) {
    const double hn = h - dphi * va, van = va + dphi * h;
    const double scale = T / std::sqrt(hn * hn + van * van);
    h_out = hn * scale;
    va_out = van * scale;
  };
  for (int it = 0;; ++it) {
    const double a00 = -e.dx_dH * VA + e.dx_dV * H, a10 = -e.dz_dH * VA + e.dz_dV * H;
    const double a01 = e.dx_dl - w * e.dx_dV, a11 = e.dz_dl - w * e.dz_dV;
    const double inv_det = 1.0 / (a00 * a11 - a01 * a10);
    const double dphi = (a01 * rz - a11 * rx) * inv_det;
    const double dl = (a10 * rx - a00 * rz) * inv_det;
    const bool step_ok = finite(dphi) && finite(dl);
    if (max_abs(rx, rz) <= tol) {  // the last step unchecked if small, as in newton_length
      if (step_ok && std::abs(dl) <= kPolish * l && std::abs(dphi * VA) <= kPolish * H) {
        turn(H, VA, dphi, H, VA);
        l += dl;
      }
      return CatenaryStatus::Ok;
    }
    if (it == max_it || !step_ok) return CatenaryStatus::NotConverged;
    ++iterations;
    double alpha = 1.0;
    if (l + dl < 0.1 * l) alpha = 0.9 * l / -dl;
    bool accepted = false;
    for (int k = 0; k < 40 && !accepted; ++k, alpha *= 0.5) {
      double Hn, VAn;
      turn(H, VA, alpha * dphi, Hn, VAn);
      if (!(Hn >= 0.1 * H)) continue;
      const double ln = l + alpha * dl;
      const CatenaryEndpoint en = endpoint(Hn, VAn - w * ln, ln, w, inv_EA);
      const double rxn = en.x_m - x_A, rzn = en.z_m - z_A, fn = rxn * rxn + rzn * rzn;
      if (finite(fn) && fn <= (1.0 - 2e-4 * alpha) * f) {
        H = Hn;
        VA = VAn;
        l = ln;
        e = en;
        rx = rxn;
        rz = rzn;
        f = fn;
        accepted = true;
      }
    }
    if (!accepted) return CatenaryStatus::NotConverged;
  }
}

// The taut estimate at fixed t_A: mean tension T_m = t_A - w z / 2, H = T_m x / c, the catenary
// of that H through both ends (lam = w c / (2 T_m)) for the stretched length S, l = S / (1 + T_m /
// EA), and V from the catenary as in cold_start_length; (H, V_A) scaled to length t_A.
void cold_start_tension(double x, double z, double T, double w, double inv_EA, double& H,
                        double& VA, double& l) {
  const double c = std::hypot(x, z);
  const double Tm = std::max(T - 0.5 * w * z, 0.5 * T);
  const double lam = std::min(w * c / (2.0 * Tm), 50.0);
  double f, df;
  sinhc_m1(lam, f, df);
  const double S = std::hypot(z, x * (1.0 + f));
  l = S / (1.0 + Tm * inv_EA);
  const double wS = w * l / S;
  H = wS * x / (2.0 * lam);
  VA = 0.5 * wS * z / std::tanh(lam) + 0.5 * w * l;
  double n = std::hypot(H, VA);
  if (!finite(n) || !(n > 0.0) || !finite(l) || !(l > 0.0) || !(H > 0.0)) {
    H = x;  // T = 0 and the like: the chord's direction and length
    VA = z;
    l = c;
    n = c;
  }
  H *= T / n;
  VA *= T / n;
}

}  // namespace

CatenaryEndpoint catenary_endpoint(double H_N, double V_N, double l_m,
                                   const CatenaryParams& params) {
  return endpoint(H_N, V_N, l_m, params.weight_N_per_m, 1.0 / params.EA_N);
}

CatenaryStatus solve_catenary(double x_A, double z_A, double l, const CatenaryParams& params,
                              CatenaryState& state) {
  state.iterations = 0;
  if (!valid_params(params) || !finite(x_A) || x_A < 0.0 || !finite(z_A) || !finite(l) ||
      !(l > 0.0)) {
    invalidate(state);
    return CatenaryStatus::InvalidInput;
  }
  const double w = params.weight_N_per_m, inv_EA = 1.0 / params.EA_N;
  // The tolerance, raised to the map's own rounding (~ l ulp) for a cable thousands of times
  // longer than its chord.
  const double c = norm2(x_A, z_A), tol = kCatenaryTolerance * (c + 1.0) + kCatenaryRounding * l;
  if (w == 0.0) {  // straight; slack (no force) when l >= c
    if (l >= c) return accept(state, 0.0, 0.0, l);
    if (inv_EA == 0.0) {
      invalidate(state);
      return CatenaryStatus::NoSolution;
    }
    const double T = (c - l) / (l * inv_EA);
    return accept(state, T * x_A / c, T * z_A / c, l);
  }
  if (x_A <= tol) return vertical_length(z_A, l, w, inv_EA, state);
  if (inv_EA == 0.0 && l <= c) {
    invalidate(state);
    return CatenaryStatus::NoSolution;
  }
  if (state.valid && finite(state.H_N) && state.H_N > 0.0 && finite(state.V_N)) {
    double H = state.H_N, V = state.V_N;
    if (newton_length(x_A, z_A, l, w, inv_EA, tol, kWarmIterations, true, H, V, state.iterations) ==
        CatenaryStatus::Ok)
      return accept(state, H, V, l);
  }
  double H, V;
  cold_start_length(x_A, z_A, l, w, inv_EA, H, V);
  if (finite(H) && H > 0.0 && finite(V) &&
      newton_length(x_A, z_A, l, w, inv_EA, tol, kCatenaryMaxIterations - state.iterations, false,
                    H, V, state.iterations) == CatenaryStatus::Ok)
    return accept(state, H, V, l);
  invalidate(state);
  return CatenaryStatus::NotConverged;
}

CatenaryStatus solve_catenary_for_tension(double x_A, double z_A, double T,
                                          const CatenaryParams& params, CatenaryState& state,
                                          double& l_out) {
  state.iterations = 0;
  const double c = norm2(x_A, z_A);
  if (!valid_params(params) || !finite(x_A) || x_A < 0.0 || !finite(z_A) || !finite(T) || T < 0.0 ||
      !(c > 0.0)) {
    invalidate(state);
    return CatenaryStatus::InvalidInput;
  }
  const double w = params.weight_N_per_m, inv_EA = 1.0 / params.EA_N;
  const double tol = kCatenaryTolerance * (c + 1.0);
  auto done = [&](double H, double V, double l) {
    l_out = l;
    return accept(state, H, V, l);
  };
  if (w == 0.0) return done(T * x_A / c, T * z_A / c, c / (1.0 + T * inv_EA));
  if (x_A <= tol) {
    // Vertical: A above B, the taut cable hanging from A (V = t_A - w l >= 0),
    //   z = l + (t_A l - w l^2 / 2) / EA, increasing in l up to l = t_A / w;
    // A below B, straight down from B (V_A = -t_A): z = -l - (t_A l + w l^2 / 2) / EA.
    const double b = 1.0 + T * inv_EA, a2 = 2.0 * w * inv_EA * z_A;  // 4 a c of the quadratics
    if (z_A >= 0.0) {
      const double disc = b * b - a2;
      const double l = disc >= 0.0 ? 2.0 * z_A / (b + std::sqrt(disc)) : kInf;
      if (l > 0.0 && w * l <= T * (1.0 + 1e-15)) return done(0.0, std::max(T - w * l, 0.0), l);
      invalidate(state);
      return CatenaryStatus::NoSolution;
    }
    const double l = -2.0 * z_A / (b + std::sqrt(b * b - a2));
    return done(0.0, -T - w * l, l);
  }
  double H, VA, l;
  if (state.valid && finite(state.H_N) && state.H_N > 0.0 && finite(state.V_N) &&
      finite(state.l_m) && state.l_m > 0.0) {
    l = state.l_m;
    H = state.H_N;
    VA = state.V_N + w * l;
    const double scale = T / norm2(H, VA);  // the previous angle at the new tension
    H *= scale;
    VA *= scale;
    if (finite(scale) && H > 0.0 &&
        newton_tension(x_A, z_A, T, w, inv_EA, tol, kWarmIterations, H, VA, l, state.iterations) ==
            CatenaryStatus::Ok)
      return done(H, VA - w * l, l);
  }
  cold_start_tension(x_A, z_A, T, w, inv_EA, H, VA, l);
  if (H > 0.0 &&
      newton_tension(x_A, z_A, T, w, inv_EA, tol, kCatenaryMaxIterations - state.iterations, H, VA,
                     l, state.iterations) == CatenaryStatus::Ok)
    return done(H, VA - w * l, l);
  invalidate(state);
  return CatenaryStatus::NotConverged;
}

namespace {

struct Plane {
  Vec3 d;   // A - B
  Vec3 up;  // unit
  Vec3 h;   // the horizontal part of d
  double x, z;
};

bool plane_of(const Vec3& B, const Vec3& A, const Vec3& up, Plane& p) {
  const double n2 = up.squaredNorm();
  if (!B.allFinite() || !A.allFinite() || !up.allFinite() || std::abs(n2 - 1.0) > 1e-6)
    return false;
  p.up = up / std::sqrt(n2);
  p.d = A - B;
  p.z = p.d.dot(p.up);
  p.h = p.d - p.z * p.up;
  p.h -= p.h.dot(p.up) * p.up;  // once more: h . up was of the order of |d| ulp
  p.x = p.h.norm();
  return true;
}

void fill_forces(const Plane& p, double w, const CatenaryState& s, CatenaryForces& out) {
  const Vec3& up = p.up;
  const double H = s.H_N, V = s.V_N, VA = V + w * s.l_m;
  const Vec3 Hh = H > 0.0 ? Vec3((H / p.x) * p.h) : Vec3::Zero();
  out.force_on_platform_N = Hh + V * up;
  out.force_on_frame_N = -(Hh + VA * up);
  out.t_B_N = std::sqrt(H * H + V * V);
  out.t_A_N = std::sqrt(H * H + VA * VA);
  const double c = p.d.norm();
  const Vec3 chord = c > 0.0 ? Vec3(-p.d / c) : Vec3(-up);  // from A toward B
  out.s_B = out.t_B_N > 0.0 ? Vec3(-out.force_on_platform_N / out.t_B_N) : chord;
  out.s_A = out.t_A_N > 0.0 ? Vec3(out.force_on_frame_N / out.t_A_N) : chord;
  out.l_m = s.l_m;
}

}  // namespace

CatenaryStatus catenary_forces(const Vec3& B, const Vec3& A, const Vec3& up, double l_m,
                               const CatenaryParams& params, CatenaryState& state,
                               CatenaryForces& out) {
  out = CatenaryForces();
  out.l_m = l_m;
  Plane p;
  if (!plane_of(B, A, up, p)) {
    invalidate(state);
    state.iterations = 0;
    return CatenaryStatus::InvalidInput;
  }
  const CatenaryStatus status = solve_catenary(p.x, p.z, l_m, params, state);
  if (status == CatenaryStatus::Ok) fill_forces(p, params.weight_N_per_m, state, out);
  return status;
}

CatenaryStatus catenary_forces_for_tension(const Vec3& B, const Vec3& A, const Vec3& up,
                                           double t_A_N, const CatenaryParams& params,
                                           CatenaryState& state, CatenaryForces& out) {
  out = CatenaryForces();
  Plane p;
  if (!plane_of(B, A, up, p)) {
    invalidate(state);
    state.iterations = 0;
    return CatenaryStatus::InvalidInput;
  }
  double l = 0.0;
  const CatenaryStatus status = solve_catenary_for_tension(p.x, p.z, t_A_N, params, state, l);
  if (status == CatenaryStatus::Ok) fill_forces(p, params.weight_N_per_m, state, out);
  return status;
}

}  // namespace cdpr
