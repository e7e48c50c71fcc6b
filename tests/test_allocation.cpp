// No heap allocation in the real-time path: Controller::compute of every registered controller
// (with every real-time tension method and with the tension guard), every real-time tension
// method on feasible and infeasible wrenches, the plant derivative with inertial, heavy cables,
// one rk4_step of the closed loop, the pose estimator's sample, and the disturbances and
// trajectories evaluated per stage, and Simulator::step() (continuous and sampled control, with
// the estimator, a delay line, noise and the log).
//
// malloc, calloc, realloc, free and the aligned allocators are interposed in this executable
// (forwarding to glibc's __libc_* entry points), so allocations through operator new, Eigen
// and C code are all seen. A thread-local flag switches counting on around the measured calls
// only; each call is made once before counting (warm-up).
#include <gtest/gtest.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <random>

#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/disturbance.hpp"
#include "cdpr/dynamics/plant.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/sim/estimator.hpp"
#include "cdpr/sim/simulator.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "cdpr/trajectory/trajectory.hpp"
#include "test_util.hpp"

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace {
thread_local bool g_counting = false;
thread_local long g_allocations = 0;
inline void note() {
  if (g_counting) ++g_allocations;
}
}  // namespace

extern "C" {
void* malloc(std::size_t n) noexcept {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  note();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) noexcept {
  if (p) note();
  __libc_free(p);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  note();
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) noexcept {
  note();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) noexcept {
  note();
  void* p = __libc_memalign(alignment, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}

namespace cdpr {
namespace {

/// Allocations (and frees) made by f(); f runs once uncounted first.
template <class F>
long allocations(F&& f) {
  f();
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations;
}

// Where the sanity check stores its pointers, so the compiler cannot elide the allocations.
void* volatile g_sink = nullptr;

TEST(Allocation, TheInterposerSeesAllocations) {
  // Guards against a silently inactive interposer (then every test below would pass).
  EXPECT_GE(allocations([] {
              g_sink = std::malloc(64);
              std::free(g_sink);
            }),
            2);
  EXPECT_GE(allocations([] {
              int* p = new int(3);
              g_sink = p;
              delete p;
            }),
            2);
  EXPECT_GE(allocations([] {
              Eigen::MatrixXd m = Eigen::MatrixXd::Random(30, 30);
              g_sink = m.data();
            }),
            2);
}

struct Fixture {
  RobotModel robot{default_robot_params()};
  KinematicsData kd{robot};
  Reference ref;
  Measurement y;
  Fixture() {
    std::mt19937_64 rng(21);
    ref.pose = test::random_pose(rng, 0.2);
    ref.twist = test::random_vec6(rng, 0.3);
    ref.accel = test::random_vec6(rng, 1.0);
    y.pose = test::random_pose(rng, 0.2);
    y.twist = test::random_vec6(rng, 0.3);
    inverse_kinematics(robot, y.pose, kd);
    y.L = kd.L;
    y.Ldot = kd.J * y.twist;
  }
};

TEST(Allocation, EveryControllerComputeIsAllocationFree) {
  Fixture fx;
  for (const std::string& type : controller_registry().names())
    for (const TensionMethodEntry* td : tension_method_registry().entries()) {
      if (!td->realtime) continue;
      for (const TensionGuard guard : {TensionGuard::None, TensionGuard::NullSpaceShift}) {
        ControllerConfig cfg;
        cfg.type = type;
        cfg.tension_distribution = td->name;
        cfg.guard = guard;
        cfg.coriolis_feedforward = true;
        const auto ctrl = make_controller(fx.robot, cfg);
        // A first call, then one at a later time: a stateful law (integrator, observer,
        // adaptation) updates its states only when the reference time advances.
        Reference later = fx.ref;
        later.t_s = fx.ref.t_s + 1e-3;
        EXPECT_EQ(allocations([&] {
                    ctrl->compute(fx.y, fx.ref);
                    ctrl->compute(fx.y, later);
                  }),
                  0)
            << type << " / " << td->name << " / " << to_string(guard);
      }
    }
}

TEST(Allocation, EveryRealtimeTensionMethodIsAllocationFree) {
  Fixture fx;
  const Mat6M W = structure_matrix(fx.kd);
  const Vec6 G = fx.robot.gravity_wrench(fx.y.pose.R_world_platform);
  Vec6 big;
  big << 3000, -2000, 1000, 300, -200, 100;  // far outside the feasible set
  for (const TensionMethodEntry* e : tension_method_registry().entries()) {
    if (!e->realtime) continue;
    for (const Vec6& F : {G, Vec6(G + big)}) {
      VecM t;
      EXPECT_EQ(allocations([&] { e->solve(W, F, test::bounds(W, 10.0, 500.0), t); }), 0)
          << e->name;
    }
  }
  // The Ceres reference is flagged non-real-time because it allocates: the counter sees it.
  const TensionMethodEntry& ref = tension_method_registry().at("reference");
  EXPECT_FALSE(ref.realtime);
  VecM tr;
  EXPECT_GT(allocations([&] { ref.solve(W, G, test::bounds(W, 10.0, 500.0), tr); }), 0);
  for (const char* name :
       {"pseudo_inverse", "closed_form", "improved_closed_form", "exact", "active_set"}) {
    const TdSolveFn solve = tension_method(name).solve;  // the lookup may allocate, the call not
    VecM t;
    EXPECT_EQ(allocations([&] { solve(W, G, test::bounds(W, 10.0, 500.0), t); }), 0) << name;
    VecM tg = VecM::Constant(fx.robot.num_cables(), 5.0);
    EXPECT_EQ(allocations([&] { guard_tensions(W, test::bounds(W, 10.0, 500.0), tg); }), 0);
    EXPECT_EQ(allocations([&] { tension_slack(W, G, test::bounds(W, 10.0, 500.0)); }), 0);
  }
}

TEST(Allocation, PlantDerivativeAndRk4StepAreAllocationFree) {
  Fixture fx;
  RobotParams p = default_robot_params();
  p.cable_density_kg_per_m = 0.2;
  const RobotModel heavy(p);
  for (const CableOptions cables :
       {CableOptions{false, false}, CableOptions{true, false}, CableOptions{true, true}}) {
    const Plant plant(heavy, cables);
    DynamicsData d(heavy);
    PlantState s0 = PlantState::at_rest(fx.y.pose);
    s0.v_world = fx.y.twist.head<3>();
    s0.w_world = fx.y.twist.tail<3>();
    const StateVec x0 = pack(s0);
    const VecM t = VecM::Constant(heavy.num_cables(), 50.0);
    const Vec6 wd = Vec6::Constant(1.0);
    StateVec dx;
    EXPECT_EQ(allocations([&] { plant.derivative(x0, t, wd, d, dx); }), 0);

    // One closed-loop RK4 step as the simulator runs it: measure, reference, control, plant.
    ControllerConfig cfg;
    cfg.type = "integrated";
    const auto ctrl = make_controller(heavy, cfg);
    const auto traj = make_helix(HelixParams{});
    DisturbanceSpec ds;
    ds.type = "random";
    ds.options.set("amplitude", OptionValue::of_vec6(Vec6::Ones()));
    const auto dist = make_disturbance(ds);
    Measurement y;
    Reference ref;
    auto rhs = [&](double time, const StateVec& xs, StateVec& out) {
      const PlantState s = unpack(xs);
      inverse_kinematics(heavy, s.pose(), d.kin);
      y.pose = s.pose();
      y.twist = s.twist();
      y.L = d.kin.L;
      y.Ldot = d.kin.J * y.twist;
      traj->evaluate(time, ref);
      const ControlOutput& o = ctrl->compute(y, ref);
      // Both entry points: the one that unpacks x itself, and the simulator's, which hands over
      // the pose and twist it has already unpacked.
      if (time == 0.1)
        plant.derivative(xs, o.tensions_N, dist->at(time), d, out, true);
      else
        plant.derivative(xs, y.pose, y.twist, o.tensions_N, dist->at(time), d, out, true);
    };
    StateVec x = x0;
    EXPECT_EQ(allocations([&] { rk4_step(x, 0.1, 5e-5, rhs); }), 0);
  }
}

TEST(Allocation, PoseEstimatorSamplesWithoutAllocating) {
  // docs/MODEL.md §State estimation: one forward kinematics solve per control sample (or RK4
  // stage), the differentiator or J^+ Ldot, on lengths a little off the last estimate.
  Fixture fx;
  SimOptions o;
  o.sampled = true;
  o.estimator = EstimatorKind::ForwardKinematics;
  PoseEstimator est(fx.robot, o);
  est.reset(fx.ref);
  Measurement y = fx.y;
  EXPECT_EQ(allocations([&] {
              y.L = fx.y.L;
              y.L[0] += 1e-5;
              est.sample(y, fx.y.pose);
            }),
            0);
  EXPECT_EQ(allocations([&] {
              y.L = fx.y.L;
              y.L[1] -= 1e-5;
              est.evaluate(y, fx.y.pose);
            }),
            0);
  EXPECT_GT(est.stats().calls, 0);
}

TEST(Allocation, DisturbancesAndTrajectoriesEvaluateWithoutAllocating) {
  for (const std::string& name : disturbance_registry().names()) {
    DisturbanceSpec spec;
    spec.type = name;
    const auto d = make_disturbance(spec);
    Vec6 w;
    EXPECT_EQ(allocations([&] { w = d->at(0.3); }), 0) << name;
  }
  Pose a, b;
  b.p_world = Vec3(0.1, 0.1, 0.0);
  const std::unique_ptr<Trajectory> trajs[] = {make_helix(HelixParams{}), make_hold(a, 1.0),
                                               make_point_to_point(a, b, 1.0)};
  for (const auto& tr : trajs) {
    Reference r;
    EXPECT_EQ(allocations([&] { tr->evaluate(0.4, r); }), 0) << tr->describe();
  }
}

}  // namespace
}  // namespace cdpr

namespace cdpr {
namespace {

TEST(Allocation, SimulatorStepIsAllocationFree) {
  // The whole loop as a host steps it: measurement, controller, RK4, metrics and log rows
  // (reserved at reset), in both modes; and with the host's command (set_command).
  for (const int mode : {0, 1, 2}) {
    Scenario sc;
    sc.plant_robot = std::make_shared<const RobotModel>(default_robot_params());
    sc.controller_robot = sc.plant_robot;
    sc.trajectory = make_helix(HelixParams{});
    sc.controller.type = mode == 1 ? "idc_eso" : "integrated";
    sc.sim.check_interference = true;
    if (mode == 1) {
      sc.sim.sampled = true;
      sc.sim.rate_hz = 2000;
      sc.sim.delay_samples = 1;
      sc.sim.noise_length_m = 1e-6;
      sc.sim.estimator = EstimatorKind::ForwardKinematics;
      sc.controller.gain_scale = 0.05;
    }
    Simulator sim(sc);
    for (int i = 0; i < 10; ++i) sim.step();
    const VecM hold = sim.commanded_tensions();
    EXPECT_EQ(allocations([&] {
                for (int i = 0; i < 20; ++i) {
                  if (mode == 2) sim.set_command(hold);
                  sim.step();
                  (void)sim.measurement();
                }
              }),
              0)
        << "mode " << mode;
    EXPECT_EQ(sim.status(), StepStatus::Running);
  }
}

}  // namespace
}  // namespace cdpr
