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

// The whole loop with the estimator (issue of the whole-loop analysis, docs/MODEL.md §Whole-loop
// stability): 1 kHz, one sample of delay, forward kinematics with a 100 Hz velocity filter:
// 12 + 24 + 28 = 64 states (idc, integrated) and 88 with the observer (idc_eso), gain scale
// 0.01. What `cdpr stability` costs for one controller: the lowest stable rate plus one
// analysis at the scenario's rate (the curve and the map are options). Target: < 2 s.
Scenario with_estimator(const std::string& type) {
  Scenario sc = paper(type);
  sc.sim.sampled = true;
  sc.sim.rate_hz = 1000.0;
  sc.sim.delay_samples = 1;
  sc.sim.estimator = EstimatorKind::ForwardKinematics;
  sc.sim.velocity_bandwidth_hz = 100.0;
  // The paper's gains are unstable at every rate through a 100 Hz filter (its derivative action
  // is far faster than the filter); the gain rule's scale at 1 kHz is below 0.01.
  sc.controller.gain_scale = 0.01;
  return sc;
}

void BM_WholeLoopStabilityFk(benchmark::State& st, const std::string& type) {
  const Scenario sc = with_estimator(type);
  for (auto _ : st) {
    const RateBoundary b = min_stable_rate(sc);
    const SampledAnalysis a = analyse_sampled(sc, 1000.0);
    benchmark::DoNotOptimize(b.min_stable_rate_hz);
    st.counters["evaluations"] = b.evaluations + 1;
    st.counters["states"] = a.states;
  }
}
BENCHMARK_CAPTURE(BM_WholeLoopStabilityFk, idc, std::string("idc"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WholeLoopStabilityFk, idc_eso, std::string("idc_eso"))
    ->Unit(benchmark::kMillisecond);

void BM_WholeLoopAutoGainFk(benchmark::State& st) {
  const Scenario sc = with_estimator("idc");
  for (auto _ : st) benchmark::DoNotOptimize(auto_gain_scale(sc, 1000.0, 2.0));
}
BENCHMARK(BM_WholeLoopAutoGainFk)->Unit(benchmark::kMillisecond);

}  // namespace
