// Pulley inverse kinematics with the Jacobian, and the per-pose interference check, for the
// 8 cables of the default robot (docs/MODEL.md §Pulleys, §Interference). Targets: 150 ns and
// 200 ns. The no-pulley inverse kinematics is bench_kinematics' BM_InverseKinematicsAndJacobian.
//
// Run: bench_pulley --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Both cycle through a fixed seeded set of 64 poses so that no pose (and no branch) is favoured.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "../tests/test_util.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/workspace/interference.hpp"

namespace cdpr {
namespace {

const std::vector<Pose>& poses() {
  static const std::vector<Pose> out = [] {
    std::mt19937_64 rng(20261214);
    std::vector<Pose> v;
    for (int k = 0; k < 64; ++k) v.push_back(test::random_pose(rng));
    return v;
  }();
  return out;
}

// The default robot with a 5 cm pulley at every anchor, swivel axes vertical.
const RobotModel& pulley_robot() {
  static const RobotModel r = [] {
    RobotParams p = default_robot_params();
    for (const Vec3& a : p.frame_anchors_m) {
      PulleyParams q;
      q.radius_m = 0.05;
      q.axis = Vec3(0.0, 0.0, a.z() > 0 ? 1.0 : -1.0);
      p.pulleys.emplace_back(q);
    }
    return RobotModel(p);
  }();
  return r;
}

void BM_PulleyInverseKinematicsAndJacobian(benchmark::State& state) {
  const RobotModel& robot = pulley_robot();
  KinematicsData kd(robot);
  std::size_t k = 0;
  for (auto _ : state) {
    inverse_kinematics(robot, poses()[k], kd);
    k = (k + 1) % poses().size();
    benchmark::DoNotOptimize(kd.J.data());
    benchmark::DoNotOptimize(kd.L.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PulleyInverseKinematicsAndJacobian);

// The check alone, on inverse kinematics done beforehand (with pulleys: range(0) = 1).
void BM_InterferenceCheck(benchmark::State& state) {
  static const RobotModel plain(default_robot_params());
  const RobotModel& robot = state.range(0) ? pulley_robot() : plain;
  const InterferenceOptions options = default_interference_options(robot);
  std::vector<KinematicsData> kds;
  for (const Pose& x : poses()) {
    kds.emplace_back(robot);
    inverse_kinematics(robot, x, kds.back());
  }
  std::size_t k = 0;
  long hits = 0;
  for (auto _ : state) {
    const InterferenceResult r = check_interference(robot, poses()[k], kds[k], options);
    k = (k + 1) % poses().size();
    benchmark::DoNotOptimize(r.min_distance_m);
    hits += r.any();
  }
  state.counters["interfering"] =
      static_cast<double>(hits) / static_cast<double>(state.iterations());
  state.SetLabel(state.range(0) ? "with pulleys" : "no pulleys");
}
BENCHMARK(BM_InterferenceCheck)->ArgName("pulleys")->Arg(0)->Arg(1);

}  // namespace
}  // namespace cdpr
