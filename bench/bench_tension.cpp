// Tension distribution speed and success rate per method on the same 1000 seeded feasible cases
// of the default robot: a random pose (tests/test_util.hpp) and the gravity wrench plus a random
// disturbance of up to 100 N / 10 N m, kept if the Ceres reference finds it feasible.
//
// One benchmark iteration = one solve, cycling through the cases; the reported time is the mean
// per solve over the run, and with --benchmark_repetitions the median aggregate is the median of
// those means. Counter `found` = fraction of the cases the method solves within the bounds.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../tests/test_util.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr {
namespace {

struct Case {
  Mat6M W;
  Vec6 F;
};

constexpr double kTmin = 10.0, kTmax = 500.0;
// The default robot's bounds on its 8 cables.
const TensionBounds kBounds = TensionBounds::uniform(8, kTmin, kTmax);

const std::vector<Case>& cases() {
  static const std::vector<Case> c = [] {
    const RobotModel robot(default_robot_params());
    KinematicsData kd(robot);
    std::mt19937_64 rng(424242);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::vector<Case> out;
    const TdSolveFn reference = tension_method("reference").solve;
    while (out.size() < 1000) {
      inverse_kinematics(robot, test::random_pose(rng), kd);
      Case k{structure_matrix(kd), Vec6::Zero()};
      const double amp = u01(rng);
      Vec6 d = test::random_vec6(rng, 1.0);
      d.head<3>() *= 100.0 * amp;
      d.tail<3>() *= 10.0 * amp;
      k.F = robot.gravity_wrench(Mat3::Identity()) + d;
      VecM t;
      if (reference(k.W, k.F, kBounds, t).status == TdStatus::Optimal) out.push_back(k);
    }
    return out;
  }();
  return c;
}

void BM_Distribute(benchmark::State& state, const char* name) {
  const auto& cs = cases();
  const TdSolveFn solve = tension_method(name).solve;
  VecM t;
  int found = 0;
  for (const Case& c : cs) found += td_success(solve(c.W, c.F, kBounds, t).status) ? 1 : 0;
  std::size_t k = 0;
  for (auto _ : state) {
    const Case& c = cs[k];
    TdResult r = solve(c.W, c.F, kBounds, t);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(t.data());
    k = k + 1 == cs.size() ? 0 : k + 1;
  }
  state.counters["found"] = static_cast<double>(found) / static_cast<double>(cs.size());
}

// The exact method's worst feasible cases: the 10 of the 1000 with the most cables out of bounds
// at the unconstrained minimum-norm solution W^+ F (the most polygon lines to examine).
void BM_DistributeExactWorst(benchmark::State& state) {
  const auto& cs = cases();
  const TdSolveFn pseudo_inverse = tension_method("pseudo_inverse").solve;
  const TdSolveFn exact = tension_method("exact").solve;
  std::vector<std::pair<int, std::size_t>> rank;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    VecM t0;
    pseudo_inverse(cs[k].W, cs[k].F, kBounds, t0);
    int out = 0;
    for (int i = 0; i < t0.size(); ++i) out += (t0[i] < kTmin || t0[i] > kTmax) ? 1 : 0;
    rank.emplace_back(-out, k);
  }
  std::stable_sort(rank.begin(), rank.end());
  std::vector<Case> worst;
  for (std::size_t k = 0; k < 10; ++k) worst.push_back(cs[rank[k].second]);
  VecM t;
  std::size_t k = 0;
  for (auto _ : state) {
    const Case& c = worst[k];
    TdResult r = exact(c.W, c.F, kBounds, t);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(t.data());
    k = k + 1 == worst.size() ? 0 : k + 1;
  }
  state.counters["out_cables"] = static_cast<double>(-rank[9].first);
}

// The parts of the exact method on the same cases: the null space and W^+ F by the Householder
// QR (any m) and by the pivoted Gauss-Jordan elimination (m = 8), and the polygon on the latter's
// null space.
void BM_NullSpace(benchmark::State& state, bool gj) {
  const auto& cs = cases();
  detail::WFactor f;
  VecM t0;
  std::size_t k = 0;
  for (auto _ : state) {
    const Case& c = cs[k];
    const bool ok =
        gj ? detail::null_space_m8(c.W, f, &c.F, &t0) : detail::factor_w(c.W, f, true, &c.F, &t0);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(t0.data());
    benchmark::DoNotOptimize(f.N.data());
    k = k + 1 == cs.size() ? 0 : k + 1;
  }
}

void BM_Polygon(benchmark::State& state) {
  const auto& cs = cases();
  std::vector<std::pair<VecM, MatMM>> in;
  for (const Case& c : cs) {
    detail::WFactor f;
    VecM t0;
    detail::null_space_m8(c.W, f, &c.F, &t0);
    in.emplace_back(t0, f.N);
  }
  Eigen::Vector2d lam;
  std::size_t k = 0;
  for (auto _ : state) {
    const bool ok = detail::nearest_in_polygon(in[k].first, in[k].second, kBounds, lam);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(lam.data());
    k = k + 1 == in.size() ? 0 : k + 1;
  }
}

// The tension guard on the optimal tensions plus a joint-space-PD-like perturbation.
void BM_Guard(benchmark::State& state) {
  const auto& cs = cases();
  std::mt19937_64 rng(5);
  std::vector<VecM> perturbed;
  const TdSolveFn exact = tension_method("exact").solve;
  for (const Case& c : cs) {
    VecM t;
    exact(c.W, c.F, kBounds, t);
    for (int i = 0; i < t.size(); ++i) t[i] += 40.0 * test::random_vec6(rng, 1.0)[0];
    perturbed.push_back(t);
  }
  int found = 0;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    VecM t = perturbed[k];
    found += guard_tensions(cs[k].W, kBounds, t).status == TdStatus::Optimal ? 1 : 0;
  }
  std::size_t k = 0;
  for (auto _ : state) {
    VecM t = perturbed[k];
    TdResult r = guard_tensions(cs[k].W, kBounds, t);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(t.data());
    k = k + 1 == cs.size() ? 0 : k + 1;
  }
  state.counters["found"] = static_cast<double>(found) / static_cast<double>(cs.size());
}

// A registered method by name (the distributions beyond minimum 2-norm), through its workspace
// entry as a controller calls it. For rate_limited the cases are unrelated poses, so the limit
// (50 N) is often dropped: counter `limited` = fraction of calls that kept it (status Optimal).
void BM_Method(benchmark::State& state, const char* name) {
  const auto& cs = cases();
  const TensionMethodEntry& e = tension_method(name);
  VecM t;
  int found = 0, optimal = 0;
  {
    TdWorkspace ws;
    for (const Case& c : cs) {
      const TdStatus s = e.solve_ws(c.W, c.F, kBounds, t, ws).status;
      found += td_success(s) ? 1 : 0;
      optimal += s == TdStatus::Optimal ? 1 : 0;
    }
  }
  TdWorkspace ws;
  std::size_t k = 0;
  for (auto _ : state) {
    const Case& c = cs[k];
    TdResult r = e.solve_ws(c.W, c.F, kBounds, t, ws);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(t.data());
    k = k + 1 == cs.size() ? 0 : k + 1;
  }
  state.counters["found"] = static_cast<double>(found) / static_cast<double>(cs.size());
  if (std::string(name) == "rate_limited")
    state.counters["limited"] = static_cast<double>(optimal) / static_cast<double>(cs.size());
}

BENCHMARK_CAPTURE(BM_Distribute, pseudo_inverse, "pseudo_inverse");
BENCHMARK_CAPTURE(BM_Distribute, closed_form, "closed_form");
BENCHMARK_CAPTURE(BM_Distribute, improved_closed_form, "improved_closed_form");
BENCHMARK_CAPTURE(BM_Distribute, exact, "exact");
BENCHMARK_CAPTURE(BM_Distribute, active_set, "active_set");
BENCHMARK_CAPTURE(BM_Distribute, reference, "reference");
BENCHMARK(BM_DistributeExactWorst);
BENCHMARK_CAPTURE(BM_NullSpace, householder_qr, false);
BENCHMARK_CAPTURE(BM_NullSpace, gauss_jordan, true);
BENCHMARK(BM_Polygon);
BENCHMARK(BM_Guard);
BENCHMARK_CAPTURE(BM_Method, max_margin, "max_margin");
BENCHMARK_CAPTURE(BM_Method, min_inf_norm, "min_inf_norm");
BENCHMARK_CAPTURE(BM_Method, mid_range, "mid_range");
BENCHMARK_CAPTURE(BM_Method, rate_limited, "rate_limited");

}  // namespace
}  // namespace cdpr
