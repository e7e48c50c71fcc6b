// One plant derivative evaluation (kinematics + dynamics + 6x6 solve + state rates) at a
// moving state, for each cable model. Target: <= 300 ns with the inertial cable model.
#include <benchmark/benchmark.h>

#include "cdpr/dynamics/plant.hpp"
#include "cdpr/model/so3.hpp"

namespace {

using namespace cdpr;

void run(benchmark::State& st, const char* model) {
  const RobotModel robot(default_robot_params());
  CableOptions c;
  parse_cable_model(model, c);
  const Plant plant(robot, c);
  DynamicsData d(robot);
  PlantState s;
  s.p_world = Vec3(0.05, -0.1, -0.05);
  s.q_world_platform = Quat(exp_so3(Vec3(0.05, -0.03, 0.08)));
  s.v_world = Vec3(0.2, 0.1, -0.05);
  s.w_world = Vec3(0.1, 0.2, -0.1);
  const StateVec x = pack(s);
  const VecM t = VecM::Constant(robot.num_cables(), 50.0);
  const Vec6 wd = Vec6::Zero();
  StateVec dx;
  for (auto _ : st) {
    plant.derivative(x, t, wd, d, dx);
    benchmark::DoNotOptimize(dx);
    benchmark::ClobberMemory();
  }
}

void BM_PlantDerivativeMassless(benchmark::State& st) { run(st, "massless"); }
void BM_PlantDerivativeInertial(benchmark::State& st) { run(st, "inertial"); }
void BM_PlantDerivativeInertialWithWeight(benchmark::State& st) { run(st, "inertial_with_weight"); }
BENCHMARK(BM_PlantDerivativeMassless);
BENCHMARK(BM_PlantDerivativeInertial);
BENCHMARK(BM_PlantDerivativeInertialWithWeight);

}  // namespace
