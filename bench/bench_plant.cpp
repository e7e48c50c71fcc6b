// One plant derivative evaluation (kinematics + dynamics + 6x6 solve + state rates) at a
// moving state, for each cable model. Target: <= 300 ns with the inertial cable model; the
// elastic cables on winches (issue 16): <= 1.5 times the inertial model.
#include <benchmark/benchmark.h>

#include "cdpr/dynamics/plant.hpp"
#include "cdpr/model/so3.hpp"

namespace {

using namespace cdpr;

// A pose off the centre with a twist in every direction.
PlantState moving_state() {
  PlantState s;
  s.p_world = Vec3(0.05, -0.1, -0.05);
  s.q_world_platform = Quat(exp_so3(Vec3(0.05, -0.03, 0.08)));
  s.v_world = Vec3(0.2, 0.1, -0.05);
  s.w_world = Vec3(0.1, 0.2, -0.1);
  return s;
}

void run(benchmark::State& st, const char* model) {
  const RobotModel robot(default_robot_params());
  CableOptions c;
  parse_cable_model(model, c);
  const Plant plant(robot, c);
  DynamicsData d(robot);
  const PlantState s = moving_state();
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

// Elastic cables on winches (docs/MODEL.md §Elastic cables and winches): the tensions from the
// stretch, the motor forces and the drum rates on top of the plant derivative.
void run_winch(benchmark::State& st, const char* model) {
  const RobotModel robot(default_robot_params());
  CableOptions c;
  parse_cable_model(model, c);
  const Plant plant(robot, c);
  DriveModel dm;
  dm.elastic = true;
  dm.winch = true;
  dm.elasticity = {2e5, 100.0};
  dm.winch_params.inertia_kg_m2 = 0.001527;
  dm.winch_params.gear_ratio = 3.0;
  dm.winch_params.drum_radius_m = 0.1;
  dm.winch_params.coulomb_N_m = 0.01;
  const int m = robot.num_cables();
  const CableDrives drives(m, dm);
  DynamicsData d(robot);
  const PlantState s = moving_state();
  const StateVec x = pack(s);
  const Pose pose = s.pose();
  const Vec6 twist = s.twist();
  inverse_kinematics(robot, pose, d.kin);
  const VecM u = VecM::Constant(m, 50.0), lddot = VecM::Constant(m, 0.01);
  DriveStateVec z(2 * m);
  drives.initial_state(d.kin.L, d.kin.J * twist, u, z);
  const Vec6 wd = Vec6::Zero();
  StateVec dx;
  DriveStateVec dz(2 * m);
  VecM t(m), F(m);
  for (auto _ : st) {
    plant.derivative(x, pose, twist, z, drives, u, lddot, wd, d, dx, dz, t, F, false);
    benchmark::DoNotOptimize(dx);
    benchmark::DoNotOptimize(dz);
    benchmark::ClobberMemory();
  }
}

void BM_PlantDerivativeMassless(benchmark::State& st) { run(st, "massless"); }
void BM_PlantDerivativeElasticWinch(benchmark::State& st) { run_winch(st, "elastic"); }
void BM_PlantDerivativeElasticInertialWinch(benchmark::State& st) {
  run_winch(st, "elastic_inertial");
}
BENCHMARK(BM_PlantDerivativeElasticWinch);
BENCHMARK(BM_PlantDerivativeElasticInertialWinch);
void BM_PlantDerivativeInertial(benchmark::State& st) { run(st, "inertial"); }
void BM_PlantDerivativeInertialWithWeight(benchmark::State& st) { run(st, "inertial_with_weight"); }
BENCHMARK(BM_PlantDerivativeMassless);
BENCHMARK(BM_PlantDerivativeInertial);
BENCHMARK(BM_PlantDerivativeInertialWithWeight);

}  // namespace
