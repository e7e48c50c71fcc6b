// Control step of each controller, one RK4 step with continuous integrated control, and the
// paper's whole helix run. Targets: integrated step <= 1 us, RK4 step <= 4 us, helix <= 1 s.
#include <benchmark/benchmark.h>

#include <cmath>

#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/plant.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cdpr/sim/simulator.hpp"

namespace {

using namespace cdpr;

const RobotModel& robot() {
  static const RobotModel r(default_robot_params());
  return r;
}

// A measured state slightly off a reference on the helix.
void setup(Measurement& y, Reference& ref) {
  const auto helix = make_helix(HelixParams{});
  helix->evaluate(1.3, ref);
  KinematicsData kin(robot());
  y.pose = ref.pose;
  y.pose.p_world += Vec3(2e-6, -1e-6, 1.5e-6);
  y.pose.R_world_platform = exp_so3(Vec3(1e-6, 2e-6, -1e-6)) * y.pose.R_world_platform;
  y.twist = ref.twist + Vec6::Constant(1e-5);
  inverse_kinematics(robot(), y.pose, kin);
  y.L = kin.L;
  y.Ldot = kin.J * y.twist;
}

void BM_ControlStep(benchmark::State& st, const std::string& type) {
  ControllerConfig cfg;
  cfg.type = type;
  const std::unique_ptr<Controller> ctrl = make_controller(robot(), cfg);
  Measurement y;
  Reference ref;
  setup(y, ref);
  // Two references 1 us apart, alternated: the controller keeps the reference's kinematics
  // while the reference pose is unchanged, and a control step in a run always has a new one.
  Reference refs[2] = {ref, ref};
  make_helix(HelixParams{})->evaluate(1.3 + 1e-6, refs[1]);
  // The time advances at every call, so that a stateful law (integrator, observer, adaptation)
  // updates its states as in a run.
  int k = 0;
  double t = 1.3;
  for (auto _ : st) {
    t += 1e-6;
    refs[k].t_s = t;
    const ControlOutput& out = ctrl->compute(y, refs[k]);
    k ^= 1;
    benchmark::DoNotOptimize(out.tensions_N.data());
    benchmark::ClobberMemory();
  }
}
// One benchmark per registered controller: a new controller is measured without an edit here.
const bool kControlStepRegistered = [] {
  for (const std::string& name : controller_registry().names())
    benchmark::RegisterBenchmark(("BM_ControlStep/" + name).c_str(), BM_ControlStep, name);
  return true;
}();

// One RK4 step: four (measure + integrated control + inertial plant derivative) evaluations.
void BM_Rk4StepIntegrated(benchmark::State& st) {
  const std::unique_ptr<Controller> ctrl = make_controller(robot(), ControllerConfig{});
  const Plant plant(robot(), CableOptions{true, false});
  DynamicsData dyn(robot());
  const auto helix = make_helix(HelixParams{});
  Measurement y;
  Reference ref;
  setup(y, ref);
  PlantState s;
  s.p_world = y.pose.p_world;
  s.q_world_platform = Quat(y.pose.R_world_platform);
  s.v_world = y.twist.head<3>();
  s.w_world = y.twist.tail<3>();
  const StateVec x0 = pack(s);
  // As in simulate(): the measurement's IK is shared with the controller (same model object)
  // and the plant derivative, and the reference is evaluated once per distinct stage time.
  y.kinematics = &dyn.kin;
  y.kinematics_model = &robot();
  double ref_t = NAN;
  auto rhs = [&](double t, const StateVec& xs, StateVec& dx) {
    const PlantState ps = unpack(xs);
    y.pose = ps.pose();
    y.twist = ps.twist();
    inverse_kinematics(robot(), y.pose, dyn.kin);
    y.L = dyn.kin.L;
    y.Ldot.noalias() = dyn.kin.J * y.twist;
    if (t != ref_t) {
      helix->evaluate(t, ref);
      ref_t = t;
    }
    plant.derivative(xs, y.pose, y.twist, ctrl->compute(y, ref).tensions_N, Vec6::Zero(), dyn, dx,
                     true);
  };
  for (auto _ : st) {
    StateVec x = x0;
    rk4_step(x, 1.3, 5e-5, rhs);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_Rk4StepIntegrated);

// The paper scenario: 4.5 s of robot time at h = 5e-5 s, integrated control, inertial cables.
void BM_PaperHelixRun(benchmark::State& st) {
  Scenario sc;
  sc.plant_robot = std::make_shared<const RobotModel>(default_robot_params());
  sc.controller_robot = sc.plant_robot;
  sc.trajectory = make_helix(HelixParams{});
  sc.sim.log_rate_hz = 0;
  for (auto _ : st) {
    const SimResult r = simulate(sc);
    benchmark::DoNotOptimize(r.metrics.max_position_m);
  }
}
BENCHMARK(BM_PaperHelixRun)->Unit(benchmark::kMillisecond)->Iterations(1);

// One Simulator::step() of the paper scenario (a plant step of 5e-5 s in continuous control, a
// control period of 1 ms in sampled control at 1 kHz with h = 5e-5 s: 20 plant steps), the
// metrics included; what a host program pays per call from C++. Reset (untimed) at the end.
void simulator_steps(benchmark::State& st, bool sampled) {
  Scenario sc;
  sc.plant_robot = std::make_shared<const RobotModel>(default_robot_params());
  sc.controller_robot = sc.plant_robot;
  sc.trajectory = make_helix(HelixParams{});
  sc.sim.log_rate_hz = 0;
  sc.sim.sampled = sampled;
  if (sampled) sc.controller.gain_scale = 0.05;
  Simulator sim(sc);
  for (auto _ : st) {
    if (sim.step() != StepStatus::Running) {
      st.PauseTiming();
      sim.reset();
      st.ResumeTiming();
    }
  }
}
void BM_SimulatorStepContinuous(benchmark::State& st) { simulator_steps(st, false); }
BENCHMARK(BM_SimulatorStepContinuous);
void BM_SimulatorStepSampled1kHz(benchmark::State& st) { simulator_steps(st, true); }
BENCHMARK(BM_SimulatorStepSampled1kHz);

}  // namespace
