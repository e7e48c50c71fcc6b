// Fit time of the dynamic identification against data size (1k, 10k, 100k samples) and the
// number of Ceres threads (1, 2). Data: exactly consistent samples of the default robot along
// the multi-sine excitation (synthesize_dynamics), with seeded Gaussian tension noise (0.5 N),
// fitted from the nominal model with the cable-inertia model, bias on.
#include <benchmark/benchmark.h>

#include <map>
#include <random>

#include "cdpr/ident/identification.hpp"

namespace cdpr {
namespace {

const std::vector<DynSample>& data(long n) {
  static std::map<long, std::vector<DynSample>> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  RobotParams truth = default_robot_params();
  truth.mass_kg = 5.3;
  truth.com_platform_m = Vec3(0.01, -0.005, 0.015);
  const RobotModel robot(truth);
  ExcitationOptions eo;
  eo.duration_s = 10.0;
  const Excitation ex = make_excitation(robot, eo);
  auto s = synthesize_dynamics(robot, {true, false}, *ex.trajectory,
                               static_cast<double>(n - 1) / eo.duration_s);
  s.resize(static_cast<std::size_t>(n));
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 0.5);
  for (auto& x : s)
    for (int i = 0; i < x.tensions_N.size(); ++i) x.tensions_N[i] += g(rng);
  return cache.emplace(n, std::move(s)).first->second;
}

void BM_IdentifyDynamics(benchmark::State& state) {
  const long n = state.range(0);
  const auto& samples = data(n);
  const RobotModel nominal(default_robot_params());
  DynIdOptions o;
  o.fit_bias = true;
  o.tension_sigma_N = 0.5;
  o.num_threads = static_cast<int>(state.range(1));
  int iterations = 0;
  for (auto _ : state) {
    const IdResult r = identify_dynamics(nominal, samples, o);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.final_cost);
  }
  state.counters["samples"] = static_cast<double>(n);
  state.counters["threads"] = static_cast<double>(o.num_threads);
  state.counters["ceres_iterations"] = iterations;
}

BENCHMARK(BM_IdentifyDynamics)
    ->ArgsProduct({{1000, 10000, 100000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace cdpr
