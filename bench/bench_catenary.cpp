// The elastic catenary (docs/MODEL.md §Elastic catenary) for the 8 cables of a large robot: frame
// anchors at the corners of a 15 m x 11 m x 6 m box, platform anchors at the corners of a 0.5 m
// cube, w = 0.5 N/m, EA = 1e6 N. The platform runs round a closed path of 1024 poses 1.8 mm apart
// (a 0.3 m circle with a 0.1 m vertical wave about the centre), one pose per benchmark iteration,
// so each warm start is the previous pose's solution, as in the plant. Target: 2 us for all 8
// cables warm. The cold starts forget the state at every call.
//
// Run: bench_catenary --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Given the unstretched lengths (solve_catenary): each cable's length is its chord shortened by
// a 500 N strain, so the tensions are about 500 N. Given the winch tension t_A = 500 N
// (solve_catenary_for_tension): the lengths are the unknowns.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <vector>

#include "cdpr/dynamics/catenary.hpp"

namespace cdpr {
namespace {

constexpr int kCables = 8;
constexpr int kPoses = 1024;
constexpr double kTension_N = 500.0;

struct Path {
  std::array<Vec3, kCables> A;
  std::vector<std::array<Vec3, kCables>> B;      // per pose
  std::vector<std::array<double, kCables>> l_m;  // per pose
};

const CatenaryParams& params() {
  static const CatenaryParams p = [] {
    CatenaryParams q;
    q.EA_N = 1e6;
    q.weight_N_per_m = 0.5;
    return q;
  }();
  return p;
}

const Path& path() {
  static const Path out = [] {
    Path p;
    for (int i = 0; i < kCables; ++i) {
      const Vec3 sign((i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0);
      p.A[i] = Vec3(7.5 * sign.x(), 5.5 * sign.y(), 3.0 + 3.0 * sign.z());
    }
    for (int k = 0; k < kPoses; ++k) {
      const double t = 2.0 * M_PI * k / kPoses;
      const Vec3 centre(0.3 * std::cos(t), 0.3 * std::sin(t), 3.0 + 0.1 * std::sin(2.0 * t));
      std::array<Vec3, kCables> B;
      std::array<double, kCables> l;
      for (int i = 0; i < kCables; ++i) {
        const Vec3 sign((i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0);
        B[i] = centre + 0.25 * sign;
        l[i] = (p.A[i] - B[i]).norm() / (1.0 + kTension_N / params().EA_N);
      }
      p.B.push_back(B);
      p.l_m.push_back(l);
    }
    return p;
  }();
  return out;
}

// range(0): 1 warm (the state carried from the previous pose), 0 cold.
void BM_CatenaryEightCablesGivenLength(benchmark::State& state) {
  const Path& p = path();
  const Vec3 up = Vec3::UnitZ();
  const bool warm = state.range(0) != 0;
  std::array<CatenaryState, kCables> s{};
  CatenaryForces f;
  std::size_t k = 0;
  long iterations = 0, failures = 0;
  for (auto _ : state) {
    for (int i = 0; i < kCables; ++i) {
      if (!warm) s[i].valid = false;
      failures += catenary_forces(p.B[k][i], p.A[i], up, p.l_m[k][i], params(), s[i], f) !=
                  CatenaryStatus::Ok;
      iterations += s[i].iterations;
      benchmark::DoNotOptimize(f.force_on_platform_N.data());
    }
    k = (k + 1) % kPoses;
    benchmark::ClobberMemory();
  }
  const double calls = static_cast<double>(state.iterations()) * kCables;
  state.counters["newton_per_cable"] = static_cast<double>(iterations) / calls;
  state.counters["failures"] = static_cast<double>(failures);
  state.SetLabel(warm ? "warm" : "cold");
}
BENCHMARK(BM_CatenaryEightCablesGivenLength)->ArgName("warm")->Arg(1)->Arg(0);

void BM_CatenaryEightCablesGivenTension(benchmark::State& state) {
  const Path& p = path();
  const Vec3 up = Vec3::UnitZ();
  const bool warm = state.range(0) != 0;
  std::array<CatenaryState, kCables> s{};
  CatenaryForces f;
  std::size_t k = 0;
  long iterations = 0, failures = 0;
  for (auto _ : state) {
    for (int i = 0; i < kCables; ++i) {
      if (!warm) s[i].valid = false;
      failures += catenary_forces_for_tension(p.B[k][i], p.A[i], up, kTension_N, params(), s[i],
                                              f) != CatenaryStatus::Ok;
      iterations += s[i].iterations;
      benchmark::DoNotOptimize(f.force_on_platform_N.data());
    }
    k = (k + 1) % kPoses;
    benchmark::ClobberMemory();
  }
  const double calls = static_cast<double>(state.iterations()) * kCables;
  state.counters["newton_per_cable"] = static_cast<double>(iterations) / calls;
  state.counters["failures"] = static_cast<double>(failures);
  state.SetLabel(warm ? "warm" : "cold");
}
BENCHMARK(BM_CatenaryEightCablesGivenTension)->ArgName("warm")->Arg(1)->Arg(0);

}  // namespace
}  // namespace cdpr
