// The linearised stability analysis on the paper helix (9 frozen poses, h_max = 5e-5 s,
// inertial cables): the lowest stable rate per controller, one spectral radius at 1 kHz, and
// the gain rule at 1 kHz. Target (with the two 0.5 s bracket simulations `cdpr stability` adds,
// BM_StabilityBracket): <= 2 s per controller.
#include <benchmark/benchmark.h>

#include "cdpr/sim/simulation.hpp"
#include "cdpr/sim/stability.hpp"

namespace {

using namespace cdpr;

Scenario paper(const std::string& type) {
  Scenario sc;
  sc.plant_robot = std::make_shared<const RobotModel>(default_robot_params());
  sc.controller_robot = sc.plant_robot;
  sc.controller.type = type;
  sc.trajectory = make_helix(HelixParams{});
  sc.sim.log_rate_hz = 0;
  return sc;
}

void BM_MinStableRate(benchmark::State& st, const std::string& type) {
  const Scenario sc = paper(type);
  for (auto _ : st) {
    const RateBoundary b = min_stable_rate(sc);
    benchmark::DoNotOptimize(b.min_stable_rate_hz);
    st.counters["evaluations"] = b.evaluations;
    st.counters["rate_hz"] = b.min_stable_rate_hz;
  }
}
BENCHMARK_CAPTURE(BM_MinStableRate, joint, std::string("joint"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MinStableRate, idc, std::string("idc"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MinStableRate, integrated, std::string("integrated"))
    ->Unit(benchmark::kMillisecond);

// The two bracket runs of `cdpr stability`: 0.5 s held at a pose, at 0.95x and 1.05x the rate.
void BM_StabilityBracket(benchmark::State& st) {
  Scenario sc = paper("integrated");
  const RateBoundary b = min_stable_rate(sc);
  Reference r;
  sc.trajectory->evaluate(b.below.worst_t_s, r);
  sc.trajectory = make_hold(r.pose, 0.0);
  sc.sim.t_end_s = 0.5;
  sc.sim.sampled = true;
  sc.sim.offset_position_m = Vec3::Constant(1e-5);
  for (auto _ : st) {
    for (double f : {0.95, 1.05}) {
      sc.sim.rate_hz = f * b.min_stable_rate_hz;
      const SimResult res = simulate(sc);
      benchmark::DoNotOptimize(res.stability.cls);
    }
  }
}
BENCHMARK(BM_StabilityBracket)->Unit(benchmark::kMillisecond);

void BM_SpectralRadius1kHz(benchmark::State& st) {
  const Scenario sc = paper("integrated");
  for (auto _ : st) benchmark::DoNotOptimize(analyse_sampled(sc, 1000.0).spectral_radius);
}
BENCHMARK(BM_SpectralRadius1kHz)->Unit(benchmark::kMillisecond);

void BM_AutoGainScale1kHz(benchmark::State& st) {
  const Scenario sc = paper("integrated");
  for (auto _ : st) benchmark::DoNotOptimize(auto_gain_scale(sc, 1000.0, 2.0));
}
BENCHMARK(BM_AutoGainScale1kHz)->Unit(benchmark::kMillisecond);

}  // namespace
