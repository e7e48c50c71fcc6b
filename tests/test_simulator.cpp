// The Simulator object (cdpr/sim/simulator.hpp): stepping it is the same run as simulate(),
// reset() repeats a run exactly, a host that computes the command with the same controller
// gets the same run, and the cancellation flag and the set_command checks work.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>

#include "cdpr/sim/simulation.hpp"
#include "cdpr/sim/simulator.hpp"

namespace cdpr {
namespace {

Scenario scenario(const std::string& type, bool sampled) {
  Scenario sc;
  RobotParams p = default_robot_params();
  sc.plant_robot = std::make_shared<const RobotModel>(p);
  p.mass_kg *= 1.05;  // a model error, so that the error and the feedback are not zero
  sc.controller_robot = std::make_shared<const RobotModel>(p);
  sc.controller.type = type;
  HelixParams hp;
  hp.duration_s = 1.0;
  sc.trajectory = make_helix(hp);
  sc.sim.log_rate_hz = 200;
  if (sampled) {
    sc.sim.sampled = true;
    sc.sim.rate_hz = 2000;
    sc.sim.delay_samples = 1;
    sc.sim.noise_length_m = 1e-6;
    sc.sim.noise_position_m = 1e-6;
    sc.controller.gain_scale = 0.05;
  }
  return sc;
}

/// `skip_last_command`: a host's run records its held command at the end time, where the
/// built-in controller computes one more command that never acts on the plant.
void expect_same(const SimResult& a, const SimResult& b, const std::string& what,
                 bool skip_last_command = false) {
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.steps, b.steps) << what;
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(a.metrics.rms[i], b.metrics.rms[i]) << what << " dof " << i;
    EXPECT_EQ(a.metrics.max[i], b.metrics.max[i]) << what << " dof " << i;
  }
  EXPECT_EQ(a.metrics.min_tension_N, b.metrics.min_tension_N) << what;
  EXPECT_EQ(a.metrics.max_tension_N, b.metrics.max_tension_N) << what;
  EXPECT_EQ(a.metrics.rms_internal_force_N, b.metrics.rms_internal_force_N) << what;
  EXPECT_EQ(a.stability.cls, b.stability.cls) << what;
  ASSERT_EQ(a.log.size(), b.log.size()) << what;
  for (std::size_t i = 0; i < a.log.size(); ++i) {
    ASSERT_EQ(a.log[i].t_s, b.log[i].t_s) << what;
    ASSERT_TRUE((a.log[i].actual.p_world.array() == b.log[i].actual.p_world.array()).all())
        << what << " row " << i;
    if (skip_last_command && i + 1 == a.log.size()) continue;
    ASSERT_TRUE((a.log[i].tensions_N.array() == b.log[i].tensions_N.array()).all())
        << what << " row " << i << " of " << a.log.size();
  }
}

TEST(Simulator, SteppingIsTheSameRunAsSimulate) {
  for (const bool sampled : {false, true}) {
    const Scenario sc = scenario("integrated", sampled);
    const SimResult whole = simulate(sc);
    Simulator sim(sc);
    long steps = 0;
    double t_prev = sim.time_s();
    EXPECT_EQ(t_prev, 0.0);
    while (sim.step() == StepStatus::Running) {
      ++steps;
      // One step is one control period (sampled) or one plant step (continuous).
      EXPECT_NEAR(sim.time_s() - t_prev, sim.control_period_s(), 1e-12);
      t_prev = sim.time_s();
    }
    EXPECT_EQ(sim.status(), StepStatus::Finished);
    EXPECT_NEAR(sim.time_s(), sim.end_time_s(), 1e-9);
    // ceil(T_end / period) steps, the last one ending the run.
    const double periods = sim.end_time_s() / sim.control_period_s();
    EXPECT_NEAR(static_cast<double>(steps + 1), std::ceil(periods - 1e-9), 1.0);
    expect_same(whole, sim.result(), sampled ? "sampled" : "continuous");
    // A finished simulator does nothing more.
    EXPECT_EQ(sim.step(), StepStatus::Finished);
  }
}

TEST(Simulator, ResetRepeatsTheRunExactly) {
  for (const bool sampled : {false, true}) {
    Simulator sim(scenario("idc", sampled));
    for (int i = 0; i < 100; ++i) sim.step();
    sim.reset();
    EXPECT_EQ(sim.time_s(), 0.0);
    EXPECT_EQ(sim.plant_steps(), 0);
    sim.run();
    const SimResult first = sim.result();
    sim.reset();
    sim.run();
    expect_same(first, sim.result(), sampled ? "sampled" : "continuous");
  }
}

TEST(Simulator, AHostWithTheSameControllerGetsTheSameRun) {
  // Sampled control: the host reads what the built-in controller would be given (the noisy,
  // delayed sample) and computes the command with an identical controller of its own.
  const Scenario sc = scenario("idc", true);
  const SimResult inside = simulate(sc);
  Simulator sim(sc);
  const std::unique_ptr<Controller> mine = make_controller(*sc.controller_robot, sc.controller);
  mine->reset();
  const ControllerConfig& built = sim.controller().config();
  EXPECT_EQ(built.gain_scale, sc.controller.gain_scale);
  while (!sim.done()) {
    const Measurement& y = sim.measurement();
    const ControlOutput& out = mine->compute(y, sim.reference());
    sim.set_command(out.tensions_N);
    sim.step();
    EXPECT_TRUE(sim.external_control());
  }
  // IDC has no joint term, so its internal force is 0 inside and unmeasured outside alike.
  expect_same(inside, sim.result(), "host-computed IDC", true);
}

TEST(Simulator, AHostCommandActsOnThePlant) {
  // Continuous control with the host's command held over each plant step: a command that holds
  // only the weight lets the platform fall behind the helix, unlike the built-in controller.
  const Scenario sc = scenario("integrated", false);
  Simulator sim(sc);
  const VecM hold = sim.controller().model().t_min_N() * 3.0;
  for (int i = 0; i < 2000; ++i) {
    sim.set_command(hold);
    ASSERT_EQ(sim.step(), StepStatus::Running);
    ASSERT_TRUE((sim.commanded_tensions().array() == hold.array()).all());
    ASSERT_TRUE((sim.applied_tensions().array() == hold.array()).all());
  }
  const double err = (sim.state().p_world - sim.reference().pose.p_world).norm();
  sim.use_internal_controller();
  EXPECT_FALSE(sim.external_control());
  EXPECT_GT(err, 1e-3);
}

TEST(Simulator, CancellationStopsWithinAStep) {
  Simulator sim(scenario("integrated", false));
  std::atomic<bool> cancel{true};
  EXPECT_EQ(sim.run(&cancel), StepStatus::Cancelled);
  EXPECT_EQ(sim.plant_steps(), 1);
  EXPECT_EQ(sim.result().steps, 1);
  EXPECT_EQ(sim.step(), StepStatus::Cancelled);
}

TEST(Simulator, ABadCommandIsRefused) {
  Simulator sim(scenario("integrated", false));
  auto message = [&](const VecM& t) {
    try {
      sim.set_command(t);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(VecM::Zero(3)), "set_command: expected 8 tensions, got 3");
  VecM t = VecM::Constant(8, 20.0);
  t[2] = NAN;
  EXPECT_EQ(message(t), "set_command: every tension must be finite");
  EXPECT_FALSE(sim.external_control());
}

TEST(Simulator, AResultSnapshotDoesNotDisturbTheRun) {
  const Scenario sc = scenario("integrated", true);
  const SimResult whole = simulate(sc);
  Simulator sim(sc);
  for (int i = 0; i < 50; ++i) sim.step();
  const SimResult part = sim.result();
  EXPECT_EQ(part.steps, sim.plant_steps());
  EXPECT_GT(part.metrics.rms_position_m, 0.0);
  sim.run();
  expect_same(whole, sim.result(), "after a snapshot");
}

}  // namespace
}  // namespace cdpr
