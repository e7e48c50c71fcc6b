// Kinematics timings: inverse kinematics with the Jacobian at one pose (once per controller
// evaluation, four times per RK4 step), and forward kinematics from the cable lengths by Ceres
// and by the Eigen Levenberg-Marquardt solver.
//
// Run: bench_kinematics --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// FK is timed from two starts: "cold" from the home pose (no previous estimate, up to 1.1 m and
// 0.3 rad away) and "warm" from a pose 5 mm / 5 mrad off, as the previous estimate of a control
// loop. The poses cycle through a fixed seeded set so that no single pose is favoured. The
// estimator benchmark solves along a path instead, each solve from the previous sample's pose.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "../tests/test_util.hpp"
#include "cdpr/kinematics/forward_kinematics.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/estimator.hpp"
#include "cdpr/trajectory/trajectory.hpp"

namespace cdpr {
namespace {

struct FkCase {
  VecM lengths_m;
  Pose warm_guess;
};

const RobotModel& robot() {
  static const RobotModel r(default_robot_params());
  return r;
}

const std::vector<FkCase>& fk_cases() {
  static const std::vector<FkCase> cases = [] {
    std::mt19937_64 rng(20261213);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<FkCase> out;
    for (int k = 0; k < 64; ++k) {
      const Pose truth = test::random_pose(rng);
      FkCase c;
      c.lengths_m = cable_lengths(robot(), truth);
      c.warm_guess.p_world = truth.p_world + 5e-3 * Vec3(u(rng), u(rng), u(rng));
      c.warm_guess.R_world_platform =
          exp_so3(5e-3 * Vec3(u(rng), u(rng), u(rng))) * truth.R_world_platform;
      out.push_back(c);
    }
    return out;
  }();
  return cases;
}

void BM_InverseKinematicsAndJacobian(benchmark::State& state) {
  std::mt19937_64 rng(1);
  const Pose pose = test::random_pose(rng);
  KinematicsData kd(robot());
  for (auto _ : state) {
    inverse_kinematics(robot(), pose, kd);
    benchmark::DoNotOptimize(kd.J.data());
    benchmark::DoNotOptimize(kd.L.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_InverseKinematicsAndJacobian);

template <FkResult (*Solve)(const RobotModel&, const VecM&, const Pose&, const FkOptions&)>
void BM_ForwardKinematics(benchmark::State& state) {
  const bool warm = state.range(0) != 0;
  const auto& cases = fk_cases();
  const FkOptions options;
  std::size_t k = 0;
  long iterations = 0, failures = 0;
  for (auto _ : state) {
    const FkCase& c = cases[k];
    k = (k + 1) % cases.size();
    const FkResult r = Solve(robot(), c.lengths_m, warm ? c.warm_guess : Pose{}, options);
    benchmark::DoNotOptimize(r.pose.p_world.data());
    iterations += r.iterations;
    failures += r.status != FkStatus::Converged;
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["solver_iters"] = static_cast<double>(iterations) / n;
  state.counters["failures"] = static_cast<double>(failures);
  state.SetLabel(warm ? "warm start" : "cold start (home)");
}
BENCHMARK_TEMPLATE(BM_ForwardKinematics, forward_kinematics)
    ->ArgName("warm")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_ForwardKinematics, forward_kinematics_lm)
    ->ArgName("warm")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMicrosecond);

// The estimator's cost in the loop (docs/MODEL.md §State estimation): one forward kinematics
// solve per control sample along the paper's helix at 1 kHz (4501 samples over 4.5 s),
// warm-started from the previous sample's estimate, plus the differentiator; lengths exact or
// quantised to 1 um (then never exactly consistent). At the end of the path the estimator
// starts over from the reference at t = 0, as a run does.
void BM_EstimatorAlongHelix(benchmark::State& state) {
  const double q = state.range(0) != 0 ? 1e-6 : 0.0;
  const auto traj = make_helix(HelixParams{});
  SimOptions o;
  o.sampled = true;
  o.rate_hz = 1000.0;
  o.encoder_resolution_m = q;
  o.estimator = EstimatorKind::ForwardKinematics;
  std::vector<Pose> poses;
  std::vector<VecM> lengths;
  for (int k = 0; k <= 4500; ++k) {
    Reference r;
    traj->evaluate(k / o.rate_hz, r);
    VecM L = cable_lengths(robot(), r.pose);
    if (q > 0)
      for (int i = 0; i < L.size(); ++i) L[i] = q * std::round(L[i] / q);
    poses.push_back(r.pose);
    lengths.push_back(L);
  }
  Reference r0;
  traj->evaluate(0.0, r0);
  PoseEstimator est(robot(), o);
  est.reset(r0);
  Measurement y;
  y.Ldot = VecM::Zero(robot().num_cables());
  std::size_t k = 0;
  double calls = 0, iterations = 0, failures = 0;
  auto tally = [&] {  // the statistics of one pass, before a reset clears them
    const EstimatorStats s = est.stats();
    calls += static_cast<double>(s.calls);
    iterations += s.mean_iterations * static_cast<double>(s.calls);
    failures += static_cast<double>(s.failed);
  };
  for (auto _ : state) {
    y.L = lengths[k];
    est.sample(y, poses[k]);
    benchmark::DoNotOptimize(y.twist.data());
    if (++k == poses.size()) {
      k = 0;
      tally();
      est.reset(r0);
    }
  }
  tally();
  state.counters["solver_iters"] = iterations / calls;
  state.counters["failures"] = failures;
  state.SetLabel(q > 0 ? "1 um encoders" : "exact lengths");
}
BENCHMARK(BM_EstimatorAlongHelix)
    ->ArgName("quantised")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace cdpr
