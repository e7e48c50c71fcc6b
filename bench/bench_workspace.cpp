// Workspace metrics per pose on the default robot (docs/MODEL.md §Workspace metrics), and the
// workspace volume of IPAnema 3 at 5 cm resolution (studies/robots/ipanema3.json).
//
// Run: bench_workspace --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// The per-pose benchmarks cycle through a fixed seeded set of 64 poses. The volume benchmarks run
// one iteration each (seconds): rays march in 5 cm steps and bisect to 0.5 mm; the grid has
// 5 cm cells over the box of the ray boundary points grown by one cell (the frame box at 5 cm is
// 11.5 million cells).
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "../tests/test_util.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/workspace/workspace.hpp"
#include "cdpr/workspace/workspace_metrics.hpp"
#include "cdpr/workspace/workspace_volume.hpp"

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

Vec6 disturbance() {
  Vec6 h;
  h << 10, 10, 10, 1, 1, 1;
  return h;
}

// Wrench feasibility alone (64 vertex slacks), the baseline of the metrics.
void BM_EvaluatePose(benchmark::State& state) {
  const RobotModel robot(default_robot_params());
  KinematicsData kd(robot);
  std::size_t k = 0;
  for (auto _ : state) {
    const PoseCapability c = evaluate_pose(robot, poses()[k++ & 63], disturbance(), kd);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_EvaluatePose);

// Every metric: feasibility, interference, capacity margin, tension factor, cond W.
void BM_EvaluatePoseMetrics(benchmark::State& state) {
  const RobotModel robot(default_robot_params());
  const InterferenceOptions io = workspace_interference_options(robot);
  KinematicsData kd(robot);
  PoseCapability c;
  std::size_t k = 0;
  for (auto _ : state) {
    const PoseMetrics pm =
        evaluate_pose_metrics(robot, poses()[k++ & 63], disturbance(), io, MetricOptions{}, kd, c);
    benchmark::DoNotOptimize(pm);
  }
}
BENCHMARK(BM_EvaluatePoseMetrics);

// The capacity margin alone (C(8, 5) = 56 facet normals), W precomputed.
void BM_CapacityMargin(benchmark::State& state) {
  const RobotModel robot(default_robot_params());
  KinematicsData kd(robot);
  std::vector<Mat6M> Ws;
  for (const Pose& x : poses()) {
    inverse_kinematics(robot, x, kd);
    Ws.push_back(structure_matrix(kd));
  }
  const WrenchSet set = gravity_wrench_set(robot, Mat3::Identity(), disturbance());
  std::size_t k = 0;
  for (auto _ : state) {
    const double s = capacity_margin(Ws[k++ & 63], robot.tension_bounds(), set, 0.1);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_CapacityMargin);

struct Ipanema3 {
  RobotModel robot = load_robot(std::string(CDPR_SOURCE_DIR) + "/studies/robots/ipanema3.json");
  Vec3 hi = robot.params().frame_half_extent_m, lo = -robot.params().frame_half_extent_m;
  PointPredicate feasible = position_predicate(robot, Mat3::Identity(), disturbance());
  PointPredicate inside = [this](const Vec3& p) {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all() && feasible(p);
  };
  RayOptions rays() const {
    RayOptions o;
    o.level = 3;
    o.step_m = 0.05;
    o.tolerance_m = 5e-4;
    o.max_radius_m = (hi - lo).norm();
    return o;
  }
};

void BM_Ipanema3VolumeRays5cm(benchmark::State& state) {
  const Ipanema3 r;
  RayVolume v;
  for (auto _ : state) v = ray_volume(r.inside, Vec3::Zero(), r.rays());
  state.counters["volume_m3"] = v.volume_m3;
  state.counters["surface_m2"] = v.surface_m2;
}
BENCHMARK(BM_Ipanema3VolumeRays5cm)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_Ipanema3VolumeGrid5cm(benchmark::State& state) {
  const Ipanema3 r;
  const RayVolume v = ray_volume(r.inside, Vec3::Zero(), r.rays());
  Vec3 blo = Vec3::Constant(1e300), bhi = Vec3::Constant(-1e300);
  for (std::size_t k = 0; k < v.directions.size(); ++k) {
    const Vec3 p = v.radius_m[k] * v.directions[k];
    blo = blo.cwiseMin(p);
    bhi = bhi.cwiseMax(p);
  }
  blo = (blo.array() - 0.05).max(r.lo.array());
  bhi = (bhi.array() + 0.05).min(r.hi.array());
  GridVolume g;
  for (auto _ : state) g = grid_volume(r.inside, blo, bhi, 0.05);
  state.counters["volume_m3"] = g.volume_m3;
  state.counters["cells"] = static_cast<double>(g.cells);
}
BENCHMARK(BM_Ipanema3VolumeGrid5cm)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace cdpr
