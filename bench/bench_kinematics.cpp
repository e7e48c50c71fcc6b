// Kinematics timings: inverse kinematics with the Jacobian at one pose (once per controller
// evaluation, four times per RK4 step), and forward kinematics from the cable lengths by Ceres
// and by the Eigen Levenberg-Marquardt solver.
//
// Run: bench_kinematics --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// FK is timed from two starts: "cold" from the home pose (no previous estimate, up to 1.1 m and
// 0.3 rad away) and "warm" from a pose 5 mm / 5 mrad off, as the previous estimate of a control
// loop. The poses cycle through a fixed seeded set so that no single pose is favoured.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "../tests/test_util.hpp"
#include "cdpr/kinematics/forward_kinematics.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/so3.hpp"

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

}  // namespace
}  // namespace cdpr
