// The elastic catenary (docs/MODEL.md §Elastic catenary): the endpoint map against an RK4
// integration of the cable's shape and its Jacobian against central differences; solving back
// from the map's output, cold and warm; the weightless limit (the straight elastic cable) and the
// order of the weight's effect; the classical inextensible catenary of a span; statics of the 3-D
// wrapper (forces and moments); the tension-given solve against the length-given one; and the
// edge cases: no solution, vertical cables, very slack cables, random inputs that must never
// give NaN.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cdpr/dynamics/catenary.hpp"
#include "cdpr/model/so3.hpp"

namespace cdpr {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

CatenaryParams params(double EA_N, double w_N_per_m) {
  CatenaryParams p;
  p.EA_N = EA_N;
  p.weight_N_per_m = w_N_per_m;
  return p;
}

double tolerance(double x, double z) { return kCatenaryTolerance * (std::hypot(x, z) + 1.0); }

// max |(x, z)(H, V) - (x_A, z_A)| at the state's solution.
double residual(double x, double z, double l, const CatenaryParams& p, const CatenaryState& s) {
  const CatenaryEndpoint e = catenary_endpoint(s.H_N, s.V_N, l, p);
  return std::max(std::abs(e.x_m - x), std::abs(e.z_m - z));
}

struct Sample {
  double H, V, l;
  CatenaryParams p;
  std::string str() const {
    std::ostringstream o;
    o.precision(17);
    o << "H=" << H << " V=" << V << " l=" << l << " EA=" << p.EA_N << " w=" << p.weight_N_per_m;
    return o.str();
  }
};

// Forces 0.1 N .. 10 kN (V of either sign), lengths 0.1 .. 300 m, EA 1 kN .. 1 GN or infinite
// (a quarter), w 1 mN/m .. 30 N/m: taut and slack, light and heavy, steep and flat.
Sample random_sample(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Sample s;
  s.H = std::pow(10.0, -1.0 + 5.0 * u(rng));
  s.V = (u(rng) < 0.5 ? -1.0 : 1.0) * std::pow(10.0, -1.0 + 5.0 * u(rng));
  s.l = std::pow(10.0, -1.0 + 3.5 * u(rng));
  s.p = params(u(rng) < 0.25 ? kInf : std::pow(10.0, 3.0 + 6.0 * u(rng)),
               std::pow(10.0, -3.0 + 4.5 * u(rng)));
  return s;
}

// Whether (H, V) are determined to 1e-9 by (x_A, z_A) at all: the rounding of x_A and z_A
// (taken as 1e-15 of their size), carried to (H, V) by the inverse Jacobian, must stay below
// 1e-10 of H and of max(|V|, H). A taut inextensible or very stiff cable fails this: its tension
// follows from the length's last digits.
bool well_conditioned(const CatenaryEndpoint& e, double H, double V) {
  const double det = e.dx_dH * e.dz_dV - e.dx_dV * e.dz_dH;
  const double n = 1e-15 * (std::abs(e.x_m) + std::abs(e.z_m) + 1.0);
  const double dH = (std::abs(e.dz_dV) + std::abs(e.dx_dV)) / std::abs(det) * n;
  const double dV = (std::abs(e.dz_dH) + std::abs(e.dx_dH)) / std::abs(det) * n;
  return dH <= 1e-10 * H && dV <= 1e-10 * std::max(std::abs(V), H);
}

// d t_A / d l at fixed ends: < 0 on the taut branch (a longer cable holds less), > 0 on the
// slack one (a longer cable weighs more).
double dtA_dl(const CatenaryEndpoint& e, double H, double V, double l, double w) {
  const double det = e.dx_dH * e.dz_dV - e.dx_dV * e.dz_dH;
  const double dH = -(e.dz_dV * e.dx_dl - e.dx_dV * e.dz_dl) / det;
  const double dV = -(e.dx_dH * e.dz_dl - e.dz_dH * e.dx_dl) / det;
  return (H * dH + (V + w * l) * (dV + w)) / e.t_A_N;
}

// ---------------------------------------------------------------------------------------------
// The endpoint map.

// The cable's shape by classical RK4 in the unstretched arc length s from B:
//   dx/ds = H / T (1 + T / EA),  dz/ds = (V + w s) / T (1 + T / EA),  T = |(H, V + w s)|.
void integrate_shape(double H, double V, double l, const CatenaryParams& p, int n, double& x,
                     double& z) {
  const double inv_EA = 1.0 / p.EA_N, w = p.weight_N_per_m, h = l / n;
  auto f = [&](double s, double& dx, double& dz) {
    const double Vs = V + w * s, T = std::hypot(H, Vs);
    dx = H / T * (1.0 + T * inv_EA);
    dz = Vs / T * (1.0 + T * inv_EA);
  };
  x = z = 0.0;
  for (int k = 0; k < n; ++k) {
    const double s = k * h;
    double k1x, k1z, k2x, k2z, k3x, k3z, k4x, k4z;
    f(s, k1x, k1z);
    f(s + 0.5 * h, k2x, k2z);
    f(s + 0.5 * h, k3x, k3z);
    f(s + h, k4x, k4z);
    x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    z += h / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
  }
}

// The closed form against the integrated shape, to 1e-9 of the chord: taut, sagging with a low
// point, hanging from A, hanging below B, very slack, weightless, inextensible, and random
// cases whose catenary parameter H / w is at least l / 20 (so that 2e4 RK4 steps resolve it).
TEST(Catenary, ClosedFormMatchesTheIntegratedShape) {
  std::vector<Sample> cases = {
      {500.0, -2.0, 10.0, params(1e6, 0.5)}, {5.0, -10.0, 20.0, params(1e5, 1.0)},
      {20.0, 50.0, 15.0, params(kInf, 3.0)}, {5.0, -100.0, 10.0, params(1e7, 2.0)},
      {2.0, -20.0, 50.0, params(1e4, 1.0)},  {300.0, 40.0, 7.0, params(2e5, 0.0)},
      {30.0, -4.0, 8.0, params(kInf, 1e-6)}, {1e3, -1e3, 100.0, params(1e8, 20.0)},
      {1e-3, 1e-3, 1e-2, params(1e3, 1e-3)}, {0.3, -0.01, 0.5, params(1e2, 0.02)},
  };
  std::mt19937_64 rng(7);
  while (cases.size() < 200) {
    const Sample s = random_sample(rng);
    if (s.p.weight_N_per_m * s.l <= 20.0 * s.H) cases.push_back(s);
  }
  for (const Sample& s : cases) {
    const CatenaryEndpoint e = catenary_endpoint(s.H, s.V, s.l, s.p);
    double x, z;
    integrate_shape(s.H, s.V, s.l, s.p, 20000, x, z);
    const double c = std::hypot(x, z);
    EXPECT_NEAR(e.x_m, x, 1e-9 * c) << s.str();
    EXPECT_NEAR(e.z_m, z, 1e-9 * c) << s.str();
    EXPECT_NEAR(e.t_B_N, std::hypot(s.H, s.V), 1e-15 * e.t_B_N) << s.str();
    EXPECT_NEAR(e.t_A_N, std::hypot(s.H, s.V + s.p.weight_N_per_m * s.l), 1e-15 * e.t_A_N);
  }
}

// Every analytic partial derivative against central differences (steps 1e-5 of each variable's
// scale), over random cables of both kinds (with and without a low point between the ends).
TEST(Catenary, JacobianMatchesCentralDifferences) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int low_points = 0;
  for (int k = 0; k < 2000; ++k) {
    const double H = std::pow(10.0, -1.0 + 4.0 * u(rng));
    const double V = (u(rng) < 0.5 ? -1.0 : 1.0) * std::pow(10.0, -1.0 + 4.0 * u(rng));
    const double l = std::pow(10.0, -1.0 + 3.0 * u(rng));
    const CatenaryParams p =
        params(u(rng) < 0.25 ? kInf : std::pow(10.0, 3.0 + 5.0 * u(rng)), 10.0 * u(rng));
    const CatenaryEndpoint e = catenary_endpoint(H, V, l, p);
    low_points += V < 0.0 && V + p.weight_N_per_m * l > 0.0;
    const double hH = 1e-5 * H, hV = 1e-5 * std::max(std::abs(V), H), hl = 1e-5 * l;
    const CatenaryEndpoint Hp = catenary_endpoint(H + hH, V, l, p),
                           Hm = catenary_endpoint(H - hH, V, l, p);
    const CatenaryEndpoint Vp = catenary_endpoint(H, V + hV, l, p),
                           Vm = catenary_endpoint(H, V - hV, l, p);
    const CatenaryEndpoint lp = catenary_endpoint(H, V, l + hl, p),
                           lm = catenary_endpoint(H, V, l - hl, p);
    // Each partial is compared relative to the largest partial of its row (x or z) times the
    // variable's scale: what a Newton step sees.
    const double sx =
        std::max({std::abs(e.dx_dH) * H, std::abs(e.dx_dV) * hV / 1e-5, std::abs(e.dx_dl) * l});
    const double sz =
        std::max({std::abs(e.dz_dH) * H, std::abs(e.dz_dV) * hV / 1e-5, std::abs(e.dz_dl) * l});
    const std::string where = "k=" + std::to_string(k);
    EXPECT_NEAR(e.dx_dH * H, (Hp.x_m - Hm.x_m) / (2.0 * hH) * H, 1e-7 * sx) << where;
    EXPECT_NEAR(e.dz_dH * H, (Hp.z_m - Hm.z_m) / (2.0 * hH) * H, 1e-7 * sz) << where;
    EXPECT_NEAR(e.dx_dV * hV, (Vp.x_m - Vm.x_m) / 2.0, 1e-12 * sx) << where;
    EXPECT_NEAR(e.dz_dV * hV, (Vp.z_m - Vm.z_m) / 2.0, 1e-12 * sz) << where;
    EXPECT_NEAR(e.dx_dl * l, (lp.x_m - lm.x_m) / (2.0 * hl) * l, 1e-7 * sx) << where;
    EXPECT_NEAR(e.dz_dl * l, (lp.z_m - lm.z_m) / (2.0 * hl) * l, 1e-7 * sz) << where;
  }
  EXPECT_GT(low_points, 300);
}

// ---------------------------------------------------------------------------------------------
// Solving at a given length.

// Fact 1: the map's output solved back gives (H, V) to 1e-9, from a cold start and from a warm
// start 10 % off, wherever the data determine them that well (most of the samples: checked).
TEST(Catenary, SolvingTheMapsOutputRecoversTheForces) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int tested = 0, samples = 0;
  for (; samples < 20000; ++samples) {
    const Sample s = random_sample(rng);
    const CatenaryEndpoint e = catenary_endpoint(s.H, s.V, s.l, s.p);
    if (!well_conditioned(e, s.H, s.V)) continue;
    ++tested;
    const double tol = tolerance(e.x_m, e.z_m);
    for (const bool warm : {false, true}) {
      CatenaryState st;
      if (warm) {
        st.valid = true;
        st.H_N = s.H * (1.0 + 0.1 * u(rng));
        st.V_N = s.V + 0.1 * u(rng) * e.t_B_N;
      }
      ASSERT_EQ(solve_catenary(e.x_m, e.z_m, s.l, s.p, st), CatenaryStatus::Ok)
          << s.str() << " warm=" << warm;
      EXPECT_TRUE(st.valid);
      EXPECT_LE(st.iterations, kCatenaryMaxIterations);
      EXPECT_LE(residual(e.x_m, e.z_m, s.l, s.p, st), tol) << s.str();
      EXPECT_NEAR(st.H_N, s.H, 1e-9 * s.H) << s.str() << " warm=" << warm;
      EXPECT_NEAR(st.V_N, s.V, 1e-9 * std::max(std::abs(s.V), s.H)) << s.str() << " warm=" << warm;
    }
  }
  EXPECT_GT(tested, samples / 2);
}

// Fact 3: without weight the cable is straight, t = EA (chord - l) / l along the chord. With a
// small weight the force on the platform is, to first order, that plus half the cable's weight
// (moments about A: the weight acts at the middle), so |F - F_straight| / (w l / 2) -> 1 with an
// error of first order in w, and what is left is of second order: ten times less weight, a
// hundred times less. (The second-order term is large here: the sag's length, ~ w^2, is taken up
// by stretching, at EA / T = 500 times the tension's scale.)
TEST(Catenary, SmallWeightTendsToTheStraightElasticCable) {
  const double x = 8.0, z = 3.0, c = std::hypot(x, z), EA = 1e5, T0 = 200.0;
  const double l = c / (1.0 + T0 / EA);  // EA (c - l) / l = T0
  CatenaryState s;
  ASSERT_EQ(solve_catenary(x, z, l, params(EA, 0.0), s), CatenaryStatus::Ok);
  EXPECT_NEAR(s.H_N, T0 * x / c, 1e-12 * T0);
  EXPECT_NEAR(s.V_N, T0 * z / c, 1e-12 * T0);
  double previous = 0.0, previous_first = 0.0;
  for (const double w : {1e-1, 1e-2, 1e-3, 1e-4}) {
    ASSERT_EQ(solve_catenary(x, z, l, params(EA, w), s), CatenaryStatus::Ok) << w;
    const double dH = s.H_N - T0 * x / c, dV = s.V_N - T0 * z / c;
    const double first = std::hypot(dH, dV) / (0.5 * w * l) - 1.0;
    const double second = std::hypot(dH, dV + 0.5 * w * l);
    if (previous > 0.0) {
      EXPECT_NEAR(previous_first / first, 10.0, 2.5) << w;
      EXPECT_NEAR(previous / second, 100.0, 2.0) << w;
    }
    previous = second;
    previous_first = first;
  }
}

// Fact 4: the inextensible catenary of a span, from its classical equations solved by bisection:
// with lam = w x_A / (2 H), sqrt(l^2 - z_A^2) = x_A sinh(lam) / lam, and at B
// V = (w / 2) (z_A coth(lam) - l); for a level span (z_A = 0), l = (2 H / w) sinh(w x_A / (2 H))
// and V = -w l / 2.
TEST(Catenary, InextensibleSpanMatchesTheClassicalCatenary) {
  const double w = 2.0, x = 10.0;
  for (const double z : {0.0, 4.0, -7.0}) {
    for (const double l : {10.8, 11.0, 13.0, 30.0, 200.0}) {
      if (l <= std::hypot(x, z) * 1.01) continue;
      const double rho = std::sqrt(l * l - z * z) / x;
      double lo = 1e-9, hi = 50.0;  // sinh(lam) / lam increases from 1
      for (int k = 0; k < 200; ++k) {
        const double mid = 0.5 * (lo + hi);
        (std::sinh(mid) / mid < rho ? lo : hi) = mid;
      }
      const double lam = 0.5 * (lo + hi), H = w * x / (2.0 * lam);
      const double V = 0.5 * w * (z / std::tanh(lam) - l);
      if (z == 0.0) {
        EXPECT_NEAR(V, -0.5 * w * l, 1e-12 * w * l);
      }
      CatenaryState s;
      ASSERT_EQ(solve_catenary(x, z, l, params(kInf, w), s), CatenaryStatus::Ok) << z << " " << l;
      EXPECT_NEAR(s.H_N, H, 1e-9 * H) << z << " " << l;
      EXPECT_NEAR(s.V_N, V, 1e-9 * std::max(std::abs(V), H)) << z << " " << l;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The 3-D wrapper.

// Fact 5: the forces on platform and frame add up to the cable's weight; they are the 2-D
// solution turned into the cable's vertical plane; F_B = -t_B s_B and F_A = t_A s_A with unit
// tangents; and the moments balance: about B, the frame's pull at A and the weight distributed
// along the cable (its lever arm x(s) from the closed form at partial length s, integrated by
// Simpson's rule) give x_A V_A - z_A H = w int_0^l x(s) ds.
TEST(Catenary, ForcesBalanceTheWeightAndAgreeWithThePlaneSolution) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int tested = 0;
  for (int k = 0; k < 3000; ++k) {
    const Sample s = random_sample(rng);
    const CatenaryEndpoint e = catenary_endpoint(s.H, s.V, s.l, s.p);
    if (!well_conditioned(e, s.H, s.V)) continue;
    ++tested;
    const Mat3 R = exp_so3(Vec3(3.0 * u(rng), 3.0 * u(rng), 3.0 * u(rng)));
    const Vec3 ex = R.col(0), up = R.col(2);
    const Vec3 B(10.0 * u(rng), 10.0 * u(rng), 10.0 * u(rng));
    const Vec3 A = B + e.x_m * ex + e.z_m * up;
    CatenaryState s2, s3;
    ASSERT_EQ(solve_catenary(e.x_m, e.z_m, s.l, s.p, s2), CatenaryStatus::Ok) << s.str();
    CatenaryForces f;
    ASSERT_EQ(catenary_forces(B, A, up, s.l, s.p, s3, f), CatenaryStatus::Ok) << s.str();
    const double w = s.p.weight_N_per_m, VA = s2.V_N + w * s.l;
    const double t = std::max(e.t_A_N, e.t_B_N);
    EXPECT_LE((f.force_on_platform_N - (s2.H_N * ex + s2.V_N * up)).norm(), 1e-9 * t) << s.str();
    EXPECT_LE((f.force_on_frame_N + (s2.H_N * ex + VA * up)).norm(), 1e-9 * t) << s.str();
    EXPECT_LE((f.force_on_platform_N + f.force_on_frame_N + w * s.l * up).norm(), 1e-12 * t);
    EXPECT_NEAR(f.s_A.norm(), 1.0, 1e-15);
    EXPECT_NEAR(f.s_B.norm(), 1.0, 1e-15);
    EXPECT_LE((f.force_on_platform_N + f.t_B_N * f.s_B).norm(), 1e-12 * t);
    EXPECT_LE((f.force_on_frame_N - f.t_A_N * f.s_A).norm(), 1e-12 * t);
    EXPECT_NEAR(f.t_A_N, e.t_A_N, 1e-9 * t);
    EXPECT_NEAR(f.t_B_N, e.t_B_N, 1e-9 * t);
    EXPECT_EQ(f.l_m, s.l);
    if (w > 0.0 && w * s.l <= 20.0 * s.H && k % 5 == 0) {  // the moments (Simpson, 2000 steps)
      const int n = 2000;
      double integral = 0.0;
      for (int i = 0; i <= n; ++i) {
        const double si = s.l * i / n, wt = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        integral += wt * catenary_endpoint(s.H, s.V, si, s.p).x_m;
      }
      integral *= s.l / (3.0 * n);
      const double moment = e.x_m * (s.V + w * s.l) - e.z_m * s.H;
      EXPECT_NEAR(moment, w * integral, 1e-8 * (std::abs(moment) + w * s.l * e.x_m)) << s.str();
    }
  }
  EXPECT_GT(tested, 1500);
}

// ---------------------------------------------------------------------------------------------
// Solving at a given tension at A.

// Fact 6: the tension-given solve is the inverse of the length-given one. From a cold start it
// finds the configuration's length (to 1e-9) where the configuration is on the taut branch and
// well determined, with t_A exact; on the slack branch it finds the shorter, taut solution of the
// same t_A instead. From a warm start close by it comes back to the configuration either way.
// The 3-D wrapper agrees with the length-given one at the length found.
TEST(Catenary, TensionGivenSolveInvertsTheLengthGivenOne) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int taut = 0, slack = 0;
  for (int k = 0; k < 20000; ++k) {
    const Sample s = random_sample(rng);
    const double w = s.p.weight_N_per_m;
    const CatenaryEndpoint e = catenary_endpoint(s.H, s.V, s.l, s.p);
    if (!well_conditioned(e, s.H, s.V)) continue;
    const double slope = dtA_dl(e, s.H, s.V, s.l, w), T = e.t_A_N;
    // l follows from t_A, (l / t_A) |d t_A / d l| >= 0.05 (away from the fold where the taut and
    // slack branches meet, and where a start 1 % off may go to either), and the stretch is below
    // 10 %.
    if (std::abs(slope) * s.l < 0.05 * T || T > 0.1 * s.p.EA_N) continue;
    const double tol = tolerance(e.x_m, e.z_m);
    CatenaryState st;
    double l = 0.0;
    ASSERT_EQ(solve_catenary_for_tension(e.x_m, e.z_m, T, s.p, st, l), CatenaryStatus::Ok)
        << s.str();
    EXPECT_EQ(st.l_m, l);
    EXPECT_LE(residual(e.x_m, e.z_m, l, s.p, st), tol) << s.str();
    EXPECT_NEAR(catenary_endpoint(st.H_N, st.V_N, l, s.p).t_A_N, T, 1e-14 * T) << s.str();
    if (slope < 0.0) {
      ++taut;
      EXPECT_NEAR(l, s.l, 1e-9 * s.l) << s.str();
      EXPECT_NEAR(st.H_N, s.H, 1e-9 * s.H) << s.str();
      EXPECT_NEAR(st.V_N, s.V, 1e-9 * std::max(std::abs(s.V), s.H)) << s.str();
    } else {
      ++slack;
      EXPECT_LT(l, s.l * (1.0 + 1e-9)) << s.str();
    }
    // The length-given solve at the length found holds the same t_A.
    CatenaryState back;
    ASSERT_EQ(solve_catenary(e.x_m, e.z_m, l, s.p, back), CatenaryStatus::Ok) << s.str();
    EXPECT_NEAR(catenary_endpoint(back.H_N, back.V_N, l, s.p).t_A_N, T, 1e-9 * T) << s.str();
    // Warm, 0.1 % off in force and 0.01 % in length. Not where the cable's low point is within
    // 0.1 % of l from B (|V| < 1e-3 w l): hanging almost straight down from A with a small loop at
    // B, the fold where the taut solution (V > 0) meets this one is at l + V / w, that close.
    if (std::abs(s.V) < 1e-3 * w * s.l) continue;
    st.valid = true;
    st.H_N = s.H * (1.0 + 1e-3 * u(rng));
    st.V_N = s.V + 1e-3 * u(rng) * e.t_B_N;
    st.l_m = s.l * (1.0 + 1e-4 * u(rng));
    ASSERT_EQ(solve_catenary_for_tension(e.x_m, e.z_m, T, s.p, st, l), CatenaryStatus::Ok)
        << s.str();
    EXPECT_NEAR(l, s.l, 1e-9 * s.l) << s.str();
    EXPECT_LE(st.iterations, kCatenaryMaxIterations);
    if (k % 10 == 0) {  // the 3-D wrapper
      const Mat3 R = exp_so3(Vec3(u(rng), u(rng), u(rng)));
      const Vec3 up = R.col(2), B(u(rng), u(rng), u(rng));
      const Vec3 A = B + e.x_m * R.col(0) + e.z_m * up;
      CatenaryState s1, s2;
      CatenaryForces f1, f2;
      ASSERT_EQ(catenary_forces_for_tension(B, A, up, T, s.p, s1, f1), CatenaryStatus::Ok);
      ASSERT_EQ(catenary_forces(B, A, up, f1.l_m, s.p, s2, f2), CatenaryStatus::Ok);
      EXPECT_LE((f1.force_on_platform_N - f2.force_on_platform_N).norm(), 1e-9 * T) << s.str();
      EXPECT_NEAR(f1.t_A_N, T, 1e-14 * T);
    }
  }
  EXPECT_GT(taut, 3000);
  EXPECT_GT(slack, 300);
}

// ---------------------------------------------------------------------------------------------
// Edge cases.

// Fact 7a: an inextensible cable with weight needs more length than its chord; without weight
// it is straight at any tension when exactly as long, slack (no force) when longer, impossible
// when shorter.
TEST(Catenary, InextensibleCableNotLongerThanItsChordHasNoSolution) {
  const double x = 3.0, z = 4.0;  // chord 5
  CatenaryState s;
  s.valid = true;
  s.H_N = 10.0;
  EXPECT_EQ(solve_catenary(x, z, 4.9, params(kInf, 1.0), s), CatenaryStatus::NoSolution);
  EXPECT_FALSE(s.valid);
  EXPECT_EQ(s.H_N, 0.0);
  EXPECT_EQ(solve_catenary(x, z, 5.0, params(kInf, 1.0), s), CatenaryStatus::NoSolution);
  EXPECT_EQ(solve_catenary(x, z, 4.9, params(kInf, 0.0), s), CatenaryStatus::NoSolution);
  EXPECT_EQ(solve_catenary(x, z, 5.0 * (1.0 + 1e-9), params(kInf, 1.0), s), CatenaryStatus::Ok);
  EXPECT_GT(s.H_N, 1e4);  // nearly straight: a large tension
  EXPECT_EQ(solve_catenary(x, z, 5.5, params(kInf, 0.0), s), CatenaryStatus::Ok);
  EXPECT_EQ(s.H_N, 0.0);
  EXPECT_EQ(s.V_N, 0.0);
  EXPECT_EQ(solve_catenary(x, z, 5.5, params(1e5, 0.0), s), CatenaryStatus::Ok);
  EXPECT_EQ(s.H_N, 0.0);
  // An elastic cable shorter than its chord stretches: EA (c - l) / l.
  EXPECT_EQ(solve_catenary(x, z, 4.9, params(1e5, 0.0), s), CatenaryStatus::Ok);
  EXPECT_NEAR(std::hypot(s.H_N, s.V_N), 1e5 * 0.1 / 4.9, 1e-9);
  EXPECT_EQ(solve_catenary(x, z, 4.9, params(1e5, 1.0), s), CatenaryStatus::Ok);
}

// Fact 7b: a vertical cable is a straight elastic bar carrying its weight. A above B by z, taut:
// z = l + (V l + w l^2 / 2) / EA, so V = EA (z - l) / l - w l / 2 and t_A = t_B + w l; A above
// B with a cable too long for that: a loop hangs below B; A below B: the cable hangs from the
// platform, V = EA (z + l) / l - w l / 2. The 3-D wrapper, with B straight below A, pulls B up
// along `up`; a cable 1e-13 m off the vertical (within the tolerance) is solved the same way.
TEST(Catenary, VerticalCableIsAStraightBarCarryingItsWeight) {
  const double EA = 1e5, w = 2.0, l = 10.0;
  CatenaryState s;
  const double z_up = 10.01;
  ASSERT_EQ(solve_catenary(0.0, z_up, l, params(EA, w), s), CatenaryStatus::Ok);
  EXPECT_EQ(s.H_N, 0.0);
  EXPECT_NEAR(s.V_N, EA * (z_up - l) / l - 0.5 * w * l, 1e-9);
  const CatenaryEndpoint e = catenary_endpoint(s.H_N, s.V_N, l, params(EA, w));
  EXPECT_NEAR(e.z_m, z_up, 1e-12);
  EXPECT_NEAR(e.t_A_N - e.t_B_N, w * l, 1e-12);
  // A loop: V in (-w l, 0), z = l + (V l + w l^2 / 2) / EA + 2 V / w.
  ASSERT_EQ(solve_catenary(0.0, 6.0, l, params(EA, w), s), CatenaryStatus::Ok);
  EXPECT_LT(s.V_N, 0.0);
  EXPECT_GT(s.V_N, -w * l);
  EXPECT_NEAR(l + (s.V_N * l + 0.5 * w * l * l) / EA + 2.0 * s.V_N / w, 6.0, 1e-12);
  EXPECT_NEAR(catenary_endpoint(0.0, s.V_N, l, params(EA, w)).z_m, 6.0, 1e-12);
  // Inextensible: the loop only; a cable too short has no solution.
  ASSERT_EQ(solve_catenary(0.0, 6.0, l, params(kInf, w), s), CatenaryStatus::Ok);
  EXPECT_NEAR(s.V_N, -0.5 * w * (l - 6.0), 1e-12);
  EXPECT_EQ(solve_catenary(0.0, 10.5, l, params(kInf, w), s), CatenaryStatus::NoSolution);
  // A below B.
  ASSERT_EQ(solve_catenary(0.0, -10.01, l, params(EA, w), s), CatenaryStatus::Ok);
  EXPECT_NEAR(s.V_N, EA * (-10.01 + l) / l - 0.5 * w * l, 1e-9);
  EXPECT_LT(s.V_N + w * l, 0.0);
  // 3-D.
  const Vec3 up = Vec3(1.0, 2.0, 2.0) / 3.0, B(0.5, -1.0, 2.0), A = B + z_up * up;
  CatenaryForces f;
  ASSERT_EQ(catenary_forces(B, A, up, l, params(EA, w), s, f), CatenaryStatus::Ok);
  const double tB = EA * (z_up - l) / l - 0.5 * w * l;
  EXPECT_LE((f.force_on_platform_N - tB * up).norm(), 1e-9);
  EXPECT_LE((f.force_on_frame_N + (tB + w * l) * up).norm(), 1e-9);
  EXPECT_LE((f.s_A + up).norm(), 1e-15);
  EXPECT_LE((f.s_B + up).norm(), 1e-15);
  const Vec3 off = up.unitOrthogonal();
  ASSERT_EQ(catenary_forces(B, Vec3(A + 1e-13 * off), up, l, params(EA, w), s, f),
            CatenaryStatus::Ok);
  EXPECT_LE((f.force_on_platform_N - tB * up).norm(), 1e-8);
  // Slightly off the vertical (beyond the tolerance): continuous with the vertical solution.
  ASSERT_EQ(catenary_forces(B, Vec3(A + 1e-6 * off), up, l, params(EA, w), s, f),
            CatenaryStatus::Ok);
  EXPECT_LE((f.force_on_platform_N - tB * up).norm(), 1e-3);
  // Given the tension at A, hanging from A: the length that holds it.
  double lt = 0.0;
  ASSERT_EQ(solve_catenary_for_tension(0.0, z_up, tB + w * l, params(EA, w), s, lt),
            CatenaryStatus::Ok);
  EXPECT_NEAR(lt, l, 1e-12 * l);
  EXPECT_NEAR(s.V_N, tB, 1e-9);
  // ... and below B: the platform holds the cable and the tension at A.
  ASSERT_EQ(solve_catenary_for_tension(0.0, -z_up, 50.0, params(EA, w), s, lt), CatenaryStatus::Ok);
  ASSERT_EQ(solve_catenary(0.0, -z_up, lt, params(EA, w), s), CatenaryStatus::Ok);
  EXPECT_NEAR(s.V_N + w * lt, -50.0, 1e-9);
  // A tension below the weight of the hanging cable cannot hold it.
  EXPECT_EQ(solve_catenary_for_tension(0.0, z_up, 0.5 * w * z_up, params(EA, w), s, lt),
            CatenaryStatus::NoSolution);
}

// Fact 7c: a nearly slack, very long cable (100 to 10^5 times its chord, elastic and not) hangs
// in a deep loop and is solved within the iteration limit, cold and warm. (At 10^5 the map's
// rounding, ~ l ulp, is above 1e-12 of the chord: the tolerance is raised to it.)
TEST(Catenary, VeryLongSlackCableConverges) {
  for (const double EA : {1e4, 1e6, kInf}) {
    for (const double ratio : {100.0, 1000.0, 1e5}) {
      for (const double z : {0.0, 3.0, -3.0}) {
        const double x = 4.0, l = ratio * std::hypot(x, z), w = 0.5;
        CatenaryState s;
        ASSERT_EQ(solve_catenary(x, z, l, params(EA, w), s), CatenaryStatus::Ok)
            << EA << " " << ratio << " " << z;
        EXPECT_LE(residual(x, z, l, params(EA, w), s), tolerance(x, z) + kCatenaryRounding * l);
        EXPECT_LT(s.V_N, 0.0);
        EXPECT_GT(s.V_N + w * l, 0.0);
        EXPECT_LT(s.H_N, 1e-2 * w * l);  // nearly all of the weight is vertical
        const double H = s.H_N;
        // Warm from the cold solution, 1 mm further apart.
        ASSERT_EQ(solve_catenary(x + 1e-3, z, l, params(EA, w), s), CatenaryStatus::Ok);
        EXPECT_LE(s.iterations, 10);
        EXPECT_GT(s.H_N, H);
      }
    }
  }
}

// Fact 7d: random and hostile inputs give a status, never NaN: every state and force finite.
TEST(Catenary, RandomSweepNeverGivesNaN) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto wide = [&](double lo_exp, double hi_exp) {
    const double r = u(rng);
    if (r < 0.02) return 0.0;
    if (r < 0.03) return kInf;
    if (r < 0.035) return std::numeric_limits<double>::quiet_NaN();
    if (r < 0.04) return -1.0;
    return std::pow(10.0, lo_exp + (hi_exp - lo_exp) * u(rng));
  };
  int counts[4] = {0, 0, 0, 0};
  for (int k = 0; k < 10000; ++k) {
    const double x = wide(-14.0, 4.0), z = (u(rng) < 0.5 ? -1.0 : 1.0) * wide(-14.0, 4.0);
    const double l = wide(-3.0, 5.0), t = wide(-3.0, 6.0);
    const CatenaryParams p = params(wide(0.0, 12.0), wide(-6.0, 3.0));
    CatenaryState s;
    if (u(rng) < 0.5) {
      s.valid = true;
      s.H_N = wide(-3.0, 6.0);
      s.V_N = (u(rng) < 0.5 ? -1.0 : 1.0) * wide(-3.0, 6.0);
      s.l_m = wide(-3.0, 5.0);
    }
    const CatenaryStatus st = solve_catenary(x, z, l, p, s);
    ++counts[static_cast<int>(st)];
    EXPECT_TRUE(std::isfinite(s.H_N) && std::isfinite(s.V_N)) << k;
    EXPECT_EQ(s.valid, st == CatenaryStatus::Ok) << k;
    if (st == CatenaryStatus::Ok) {
      EXPECT_GE(s.H_N, 0.0) << k;
    }
    double lt = 0.0;
    const CatenaryStatus st2 = solve_catenary_for_tension(x, z, t, p, s, lt);
    EXPECT_TRUE(std::isfinite(s.H_N) && std::isfinite(s.V_N)) << k;
    if (st2 == CatenaryStatus::Ok) {
      EXPECT_TRUE(std::isfinite(lt) && lt >= 0.0) << k;
    }
    const Vec3 B(u(rng), u(rng), u(rng)), A = B + Vec3(x, 0.0, z);
    CatenaryForces f;
    catenary_forces(B, A, Vec3::UnitZ(), l, p, s, f);
    EXPECT_TRUE(f.force_on_platform_N.allFinite() && f.force_on_frame_N.allFinite()) << k;
    EXPECT_TRUE(f.s_A.allFinite() && f.s_B.allFinite()) << k;
    catenary_forces_for_tension(B, A, Vec3::UnitZ(), t, p, s, f);
    EXPECT_TRUE(f.force_on_platform_N.allFinite() && std::isfinite(f.l_m)) << k;
    // The map itself at valid arguments (H >= 0, l >= 0, EA > 0, w >= 0, all finite but EA).
    const double wm = p.weight_N_per_m, lm = l;
    if (std::isfinite(wm) && wm >= 0.0 && std::isfinite(lm) && lm >= 0.0) {
      const CatenaryEndpoint e =
          catenary_endpoint(s.H_N, s.V_N, lm, params(p.EA_N > 0 ? p.EA_N : 1.0, wm));
      EXPECT_FALSE(std::isnan(e.x_m) || std::isnan(e.z_m) || std::isnan(e.dx_dH) ||
                   std::isnan(e.dx_dV) || std::isnan(e.dz_dV) || std::isnan(e.dx_dl) ||
                   std::isnan(e.dz_dl))
          << k;
    }
  }
  // Every status occurs.
  for (int c : counts) EXPECT_GT(c, 0);
}

TEST(Catenary, InvalidInputsAreReported) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CatenaryState s;
  const CatenaryParams ok = params(1e5, 1.0);
  EXPECT_EQ(solve_catenary(nan, 1.0, 2.0, ok, s), CatenaryStatus::InvalidInput);
  EXPECT_EQ(solve_catenary(-1.0, 1.0, 2.0, ok, s), CatenaryStatus::InvalidInput);
  EXPECT_EQ(solve_catenary(1.0, 1.0, 0.0, ok, s), CatenaryStatus::InvalidInput);
  EXPECT_EQ(solve_catenary(1.0, 1.0, 2.0, params(0.0, 1.0), s), CatenaryStatus::InvalidInput);
  EXPECT_EQ(solve_catenary(1.0, 1.0, 2.0, params(1e5, -1.0), s), CatenaryStatus::InvalidInput);
  EXPECT_EQ(solve_catenary(1.0, 1.0, 2.0, params(nan, 1.0), s), CatenaryStatus::InvalidInput);
  double l = 0.0;
  EXPECT_EQ(solve_catenary_for_tension(1.0, 1.0, -1.0, ok, s, l), CatenaryStatus::InvalidInput);
  EXPECT_EQ(solve_catenary_for_tension(0.0, 0.0, 1.0, ok, s, l), CatenaryStatus::InvalidInput);
  CatenaryForces f;
  EXPECT_EQ(catenary_forces(Vec3::Zero(), Vec3::Ones(), Vec3(0.0, 0.0, 2.0), 2.0, ok, s, f),
            CatenaryStatus::InvalidInput);
  EXPECT_FALSE(s.valid);
  EXPECT_STREQ(to_string(CatenaryStatus::NotConverged), "not_converged");
}

}  // namespace
}  // namespace cdpr
