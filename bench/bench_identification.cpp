// Fit time of the dynamic identification against data size (1k, 10k, 100k samples) and the
// number of Ceres threads (1, 2). Data: exactly consistent samples of the default robot along
// the multi-sine excitation (synthesize_dynamics), with seeded Gaussian tension noise (0.5 N),
// fitted from the nominal model with the cable-inertia model, bias on.
// The calibration chain (identify_chain, `cdpr identify --fit all`) on a 10 s log at 1 kHz of a
// robot with 3 mm frame-anchor errors and every dynamic parameter off (length noise 1e-5 m,
// tension noise 0.5 N, both stated): frame anchors first, then the dynamics on them.
#include <benchmark/benchmark.h>

#include <map>
#include <random>

#include "cdpr/ident/identification.hpp"
#include "cdpr/kinematics/cable_length.hpp"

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

struct ChainData {
  std::vector<KinSample> kin;
  std::vector<DynSample> dyn;
};

const ChainData& chain_data() {
  static const ChainData d = [] {
    ChainData c;
    RobotParams truth = default_robot_params();
    truth.mass_kg = 5.4;
    truth.com_platform_m = Vec3(0.01, -0.006, 0.015);
    truth.inertia_kg_m2 << 0.038, 0.002, -0.001, 0.002, 0.035, 0.0015, -0.001, 0.0015, 0.03;
    truth.cable_density_kg_per_m = 0.009;
    std::mt19937_64 rng(3);
    std::normal_distribution<double> g(0.0, 1.0);
    for (auto& a : truth.frame_anchors_m) a += 0.003 * Vec3(g(rng), g(rng), g(rng)).normalized();
    const RobotModel robot(truth);
    ExcitationOptions eo;
    eo.duration_s = 10.0;
    const Excitation ex = make_excitation(RobotModel(default_robot_params()), eo);
    c.dyn = synthesize_dynamics(robot, {true, false}, *ex.trajectory, 1000.0);
    for (auto& x : c.dyn) {
      KinSample k;
      k.t_s = x.t_s;
      k.pose = x.pose;
      k.L_m = cable_lengths(robot, x.pose);
      for (int i = 0; i < k.L_m.size(); ++i) k.L_m[i] += 1e-5 * g(rng);
      for (int i = 0; i < x.tensions_N.size(); ++i) x.tensions_N[i] += 0.5 * g(rng);
      c.kin.push_back(k);
    }
    return c;
  }();
  return d;
}

void BM_CalibrationChain(benchmark::State& state) {
  const ChainData& d = chain_data();
  const RobotModel nominal(default_robot_params());
  KinCalOptions ko;
  ko.length_sigma_m = 1e-5;
  ko.num_threads = static_cast<int>(state.range(0));
  DynIdOptions dopt;
  dopt.tension_sigma_N = 0.5;
  dopt.num_threads = ko.num_threads;
  double kin_s = 0, dyn_s = 0;
  bool ok = true;
  for (auto _ : state) {
    const ChainResult c = identify_chain(nominal, d.kin, d.dyn, ko, dopt);
    ok = ok && c.success;
    kin_s = c.kinematics.time_s;
    dyn_s = c.dynamics.time_s;
    benchmark::DoNotOptimize(c.dynamics.final_cost);
  }
  if (!ok) state.SkipWithError("the chain failed");
  state.counters["samples"] = static_cast<double>(d.dyn.size());
  state.counters["threads"] = ko.num_threads;
  state.counters["calibration_s"] = kin_s;
  state.counters["dynamics_s"] = dyn_s;
}

BENCHMARK(BM_CalibrationChain)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace cdpr
