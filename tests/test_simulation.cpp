// Closed-loop identities: exact tracking with a perfect model, convergence of regulation, the
// Lyapunov function of paper eq. 21, sign conventions, the tension guard, divergence reports.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/plant.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/io/sim_output.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/simulation.hpp"

namespace cdpr {
namespace {

constexpr double kDeg = M_PI / 180.0;

Scenario base_scenario(const std::string& type) {
  Scenario sc;
  sc.plant_robot = std::make_shared<const RobotModel>(default_robot_params());
  sc.controller_robot = sc.plant_robot;
  sc.controller.type = type;
  sc.trajectory = make_helix(HelixParams{});
  sc.plant.cables = CableOptions{};  // massless: the controller's model is exact
  sc.sim.log_rate_hz = 0;
  return sc;
}

TEST(Simulation, ExactModelTracksTheHelixExactly) {
  // With M^ = M, G^ = G and no cable dynamics, F_IDC produces xddot_d exactly and the error
  // stays at integration rounding (started on the path at rest).
  for (const std::string type : {"idc", "integrated"}) {
    const SimResult r = simulate(base_scenario(type));
    ASSERT_EQ(r.status, RunStatus::Ok) << type;
    EXPECT_LT(r.metrics.max_position_m, 1e-9) << type;
    EXPECT_LT(r.metrics.max_rotation_deg, 1e-7) << type;
    // TD keeps t >= t_min; the integrated controller's t_j (K_pj times a ~1e-9 m error) may
    // add a rounding-sized dip below it.
    EXPECT_GT(r.metrics.min_tension_N, 10.0 - (type == "idc" ? 1e-6 : 1e-3)) << type;
    EXPECT_NEAR(r.metrics.simulated_s, 4.5, 1e-9);
  }
}

TEST(Simulation, ModelMismatchIsVisible) {
  // The same run with a 10 % heavier controller model must show a real error: the tracking
  // test above is not passing for want of a plant.
  Scenario sc = base_scenario("idc");
  RobotParams p = default_robot_params();
  p.mass_kg *= 1.1;
  sc.controller_robot = std::make_shared<const RobotModel>(p);
  const SimResult r = simulate(sc);
  EXPECT_GT(r.metrics.max_position_m, 1e-6);
}

Scenario regulation(const std::string& type) {
  Scenario sc = base_scenario(type);
  Pose home;
  home.p_world = Vec3(0.0, 0.0, -0.1);
  sc.trajectory = make_hold(home, 2.0);
  sc.sim.offset_position_m = Vec3(0.01, 0.0, 0.0);
  sc.sim.offset_rotation_rad = Vec3(0.0, 0.0, 1.0 * kDeg);
  sc.sim.t_end_s = 2.0;
  sc.sim.log_rate_hz = 50;
  return sc;
}

TEST(Simulation, RegulationConvergesForAllFourControllers) {
  for (const std::string type : {"joint", "workspace", "idc", "integrated"}) {
    const SimResult r = simulate(regulation(type));
    ASSERT_EQ(r.status, RunStatus::Ok) << type;
    const Vec6 e_end = r.log.back().error;
    EXPECT_LT(e_end.head<3>().norm(), 1e-5) << type;         // from 1 cm
    EXPECT_LT(e_end.tail<3>().norm(), 1e-3 * kDeg) << type;  // from 1 deg
  }
}

// Paper eq. 21: V = 1/2 edot^T M edot + 1/2 e_L^T K_pj e_L + 1/2 e^T K_pw e. With an exact,
// isotropic model (M constant, H = 0), a feasible W t = F and no slack, the closed loop gives
// dV/dt = -edot^T (K_vw + J^T K_vj J) edot <= 0 exactly (for isotropic K_pw the rotation-vector
// error obeys e^T de/dt = -e^T w, so the log map does not spoil it).
TEST(Simulation, LyapunovFunctionOfEq21NeverIncreases) {
  const RobotModel robot(default_robot_params());
  ControllerConfig cfg;
  cfg.type = "integrated";
  const auto ctrl_ptr = make_controller(robot, cfg);
  Controller& ctrl = *ctrl_ptr;
  const Plant plant(robot, CableOptions{});
  DynamicsData dyn(robot);
  KinematicsData kin(robot), kin_d(robot);
  Pose home;
  home.p_world = Vec3(0.0, 0.0, -0.1);
  const auto hold = make_hold(home, 1.0);
  Reference ref;
  hold->evaluate(0.0, ref);
  inverse_kinematics(robot, home, kin_d);
  PlantState s0 = PlantState::at_rest(home);
  // A 2 mm, 0.1 deg offset keeps the requested wrench inside the feasible set, which the
  // identity needs (W t = F exactly).
  s0.p_world += Vec3(0.002, 0.0, 0.0);
  s0.q_world_platform = Quat(exp_so3(Vec3(0.0, 0.0, 0.1 * kDeg)) * home.R_world_platform);
  StateVec x = pack(s0);
  Measurement y;
  bool all_feasible = true;
  auto rhs = [&](double, const StateVec& xs, StateVec& dx) {
    const PlantState s = unpack(xs);
    y.pose = s.pose();
    y.twist = s.twist();
    inverse_kinematics(robot, y.pose, kin);
    y.L = kin.L;
    y.Ldot = kin.J * y.twist;
    const ControlOutput& out = ctrl.compute(y, ref);
    all_feasible = all_feasible && td_success(out.td.status);
    plant.derivative(xs, out.tensions_N, Vec6::Zero(), dyn, dx);
  };
  auto V = [&](const StateVec& xs) {
    const PlantState s = unpack(xs);
    const Vec6 e = pose_error(ref.pose, s.pose());
    const Vec6 edot = -s.twist();
    inverse_kinematics(robot, s.pose(), kin);
    const VecM eL = kin_d.L - kin.L;
    const Mat6 M = platform_mass_matrix(robot, s.pose().R_world_platform);
    return 0.5 * edot.dot(M * edot) + 0.5 * cfg.Kpj * eL.squaredNorm() +
           0.5 * e.dot(cfg.Kpw.cwiseProduct(e));
  };
  const double V0 = V(x);
  double Vprev = V0, worst_rise = 0.0;
  const double h = 2e-5;
  for (int k = 0; k < 25000; ++k) {  // 0.5 s
    rk4_step(x, k * h, h, rhs);
    const double Vk = V(x);
    worst_rise = std::max(worst_rise, Vk - Vprev);
    Vprev = Vk;
  }
  EXPECT_TRUE(all_feasible);
  EXPECT_LT(worst_rise, 1e-9 * V0);
  EXPECT_LT(Vprev, 1e-3 * V0);  // and it really decays
}

Measurement exact_measurement(const RobotModel& robot, const Pose& pose) {
  KinematicsData kin(robot);
  inverse_kinematics(robot, pose, kin);
  Measurement y;
  y.pose = pose;
  y.L = kin.L;
  y.Ldot = VecM::Zero(robot.num_cables());
  return y;
}

TEST(Controller, LongerCableGetsMoreTension) {
  const RobotModel robot(default_robot_params());
  ControllerConfig cfg;
  cfg.type = "joint";
  const auto ctrl_ptr = make_controller(robot, cfg);
  Controller& ctrl = *ctrl_ptr;
  Reference ref;
  ref.pose.p_world = Vec3(0.05, -0.1, 0.0);
  Measurement y = exact_measurement(robot, ref.pose);
  const VecM t0 = ctrl.compute(y, ref).tensions_N;
  for (int i = 0; i < robot.num_cables(); ++i) {
    Measurement yi = y;
    yi.L[i] += 1e-4;  // cable i measured 0.1 mm longer than desired
    const VecM t = ctrl.compute(yi, ref).tensions_N;
    EXPECT_NEAR(t[i] - t0[i], cfg.Kpj * 1e-4, 1e-6);
    yi = y;
    yi.Ldot[i] = 1e-3;  // lengthening faster than desired
    EXPECT_NEAR(ctrl.compute(yi, ref).tensions_N[i] - t0[i], cfg.Kvj * 1e-3, 1e-6);
  }
}

// The controller keeps the reference's inverse kinematics while the reference pose is the same
// and takes the measured pose's from the measurement when it carries them for its own model:
// neither may change a command.
TEST(Controller, KinematicsReuseChangesNoCommand) {
  const RobotModel robot(default_robot_params());
  const RobotModel twin(default_robot_params());  // equal, but another object
  const auto helix = make_helix(HelixParams{});
  Reference ref_a, ref_b;
  helix->evaluate(1.0, ref_a);
  helix->evaluate(1.5, ref_b);
  Pose x = ref_a.pose;
  x.p_world += Vec3(0.003, -0.002, 0.001);
  Measurement y = exact_measurement(robot, x);
  y.twist = ref_a.twist;
  const auto fresh = [&](const Reference& ref, const Measurement& ym) {
    return VecM(make_controller(robot, ControllerConfig{})->compute(ym, ref).tensions_N);
  };
  const auto ctrl = make_controller(robot, ControllerConfig{});
  const VecM t_a = fresh(ref_a, y), t_b = fresh(ref_b, y);
  EXPECT_GT((t_a - t_b).norm(), 1.0);  // the two references ask for different commands
  // a, b, b, a: the cache must follow the reference pose.
  EXPECT_EQ(ctrl->compute(y, ref_a).tensions_N, t_a);
  EXPECT_EQ(ctrl->compute(y, ref_b).tensions_N, t_b);
  EXPECT_EQ(ctrl->compute(y, ref_b).tensions_N, t_b);
  EXPECT_EQ(ctrl->compute(y, ref_a).tensions_N, t_a);
  // Kinematics of the measured pose for this model are used; for another model object they are
  // ignored (here deliberately those of another pose, which would change the command).
  KinematicsData kin(robot), wrong(robot);
  inverse_kinematics(robot, x, kin);
  inverse_kinematics(robot, ref_b.pose, wrong);
  Measurement y_shared = y;
  y_shared.kinematics = &kin;
  y_shared.kinematics_model = &robot;
  EXPECT_EQ(ctrl->compute(y_shared, ref_a).tensions_N, t_a);
  y_shared.kinematics = &wrong;
  y_shared.kinematics_model = &twin;
  EXPECT_EQ(ctrl->compute(y_shared, ref_a).tensions_N, t_a);
  y_shared.kinematics_model = &robot;  // the contract broken on purpose: the test can fail
  EXPECT_NE(ctrl->compute(y_shared, ref_a).tensions_N, t_a);
}

// The simulator shares the measured pose's kinematics with the controller only when the
// controller's model is the plant's object; an equal copy computes its own. Same run, bit for bit.
TEST(Simulation, SharedKinematicsGiveTheSameRun) {
  Scenario sc = base_scenario("integrated");
  sc.plant.cables = CableOptions{true, false};
  sc.sim.offset_position_m = Vec3(0.002, -0.001, 0.0);
  sc.sim.t_end_s = 0.5;
  const SimResult shared = simulate(sc);
  sc.controller_robot = std::make_shared<const RobotModel>(default_robot_params());
  const SimResult own = simulate(sc);
  ASSERT_EQ(shared.status, RunStatus::Ok);
  EXPECT_GT(shared.metrics.max_position_m, 1e-4);  // a run with an error to track
  EXPECT_EQ(shared.metrics.max_position_m, own.metrics.max_position_m);
  EXPECT_EQ(shared.metrics.rms_position_m, own.metrics.rms_position_m);
  EXPECT_EQ(shared.metrics.rms_rotation_deg, own.metrics.rms_rotation_deg);
  EXPECT_EQ(shared.metrics.min_tension_N, own.metrics.min_tension_N);
  EXPECT_EQ(shared.metrics.max_internal_force_N, own.metrics.max_internal_force_N);
}

TEST(Controller, WorkspacePdPushesTowardTheDesiredPose) {
  const RobotModel robot(default_robot_params());
  ControllerConfig cfg;
  cfg.type = "workspace";
  const auto ctrl_ptr = make_controller(robot, cfg);
  Controller& ctrl = *ctrl_ptr;
  Reference ref;
  for (int k = 0; k < 6; ++k) {
    Pose actual;
    const double d = 1e-3;
    if (k < 3)
      actual.p_world[k] = -d;  // the platform lags the reference along -axis k
    else
      actual.R_world_platform = exp_so3(-d * Vec3::Unit(k - 3));
    const Measurement y = exact_measurement(robot, actual);
    const ControlOutput& out = ctrl.compute(y, ref);
    KinematicsData kin(robot);
    inverse_kinematics(robot, actual, kin);
    const Vec6 wrench =
        -kin.J.transpose() * out.tensions_N - robot.gravity_wrench(Mat3::Identity());
    // The net wrench beyond gravity points back to the reference: K_pw d along +axis k.
    EXPECT_NEAR(wrench[k], cfg.Kpw[k] * d, 1e-6 * cfg.Kpw[k] * d + 1e-9) << k;
  }
}

TEST(Controller, TensionGuardRestoresTMinWithoutChangingTheWrench) {
  const RobotModel robot(default_robot_params());
  ControllerConfig plain, guarded;
  plain.type = guarded.type = "integrated";
  guarded.guard = TensionGuard::NullSpaceShift;
  const auto p0 = make_controller(robot, plain), p1 = make_controller(robot, guarded);
  Controller &c0 = *p0, &c1 = *p1;
  Reference ref;
  ref.pose.p_world = Vec3(0.0, 0.0, -0.1);
  Pose actual = ref.pose;
  actual.p_world.x() += 2e-4;  // t_j of up to ~2e5 * 2e-4 = 40 N per cable: some drop below t_min
  const Measurement y = exact_measurement(robot, actual);
  const VecM t0 = c0.compute(y, ref).tensions_N;
  const ControlOutput& out = c1.compute(y, ref);
  ASSERT_LT((t0 - robot.t_min_N()).minCoeff(), 0.0);  // the unguarded command goes below t_min
  EXPECT_GE((out.tensions_N - robot.t_min_N()).minCoeff(), -1e-6);
  EXPECT_EQ(out.flags & kBelowMin, 0u);
  KinematicsData kin(robot);
  inverse_kinematics(robot, actual, kin);
  const Vec6 w0 = -kin.J.transpose() * t0, w1 = -kin.J.transpose() * out.tensions_N;
  EXPECT_LT((w1 - w0).norm(), 1e-9);
}

TEST(Simulation, DivergenceIsReported) {
  // Sampled control at the paper's gains: whatever the outcome, the report must be consistent.
  for (double rate : {200.0, 1000.0}) {
    Scenario sc = base_scenario("integrated");
    sc.sim.sampled = true;
    sc.sim.rate_hz = rate;
    sc.sim.t_end_s = 1.0;
    const SimResult r = simulate(sc);
    if (r.status == RunStatus::Diverged) {
      EXPECT_GT(r.t_diverged_s, 0.0);
      EXPECT_LE(r.t_diverged_s, 1.0);
      EXPECT_NE(r.diverged_reason, DivergenceReason::None);
    } else {
      EXPECT_LE(r.metrics.max_position_m, sc.sim.diverge_position_m);
      EXPECT_TRUE(std::isfinite(r.metrics.rms_position_m));
      EXPECT_NEAR(r.metrics.simulated_s, 1.0, 1e-9);
    }
  }
  // A bound below the initial offset must stop the run at once.
  Scenario sc = regulation("integrated");
  sc.sim.diverge_position_m = 1e-3;
  const SimResult r = simulate(sc);
  EXPECT_EQ(r.status, RunStatus::Diverged);
  EXPECT_EQ(r.t_diverged_s, 0.0);
  EXPECT_EQ(r.diverged_reason, DivergenceReason::PositionBound);
  EXPECT_STREQ(to_string(r.diverged_reason), "position error above bound");
}

// A helix far outside the workspace at speed: the distribution turns infeasible, then the
// error passes the position bound. The sentence names both, with the recorded times.
TEST(Simulation, WhyInWordsNamesTheCauseAndTheBound) {
  Scenario sc = base_scenario("integrated");
  HelixParams h;
  h.radius_m = 3.0;
  h.duration_s = 1.0;
  sc.trajectory = make_helix(h);
  sc.sim.t_end_s = 1.0;
  const SimResult r = simulate(sc);
  ASSERT_EQ(r.status, RunStatus::Diverged);
  ASSERT_GT(r.metrics.td_infeasible_steps, 0);
  ASSERT_GE(r.metrics.td_first_infeasible_s, 0.0);
  EXPECT_LE(r.metrics.td_first_infeasible_s, r.t_diverged_s);
  const std::string why = why_in_words(r, sc.sim);
  char t0[32], t1[32];
  std::snprintf(t0, sizeof t0, "%.4g", r.metrics.td_first_infeasible_s);
  std::snprintf(t1, sizeof t1, "%.4g", r.t_diverged_s);
  EXPECT_EQ(why.rfind("diverged: ", 0), 0u) << why;
  EXPECT_NE(why.find(std::string("infeasible from t = ") + t0 + " s (" +
                     std::to_string(r.metrics.td_infeasible_steps) + " steps)"),
            std::string::npos)
      << why;
  const std::string bound = r.diverged_reason == DivergenceReason::PositionBound
                                ? "the position error passed 5 cm at t = "
                                : "the rotation error passed 0.5 rad (28.65 deg) at t = ";
  EXPECT_NE(why.find(bound + t1 + " s"), std::string::npos) << why;
  // The same from the metrics JSON, and from an older record without the first time.
  nlohmann::json j = metrics_to_json(r);
  EXPECT_EQ(why_in_words(j, 0.05, 0.5), why);
  j.erase("td_first_infeasible_s");
  EXPECT_NE(why_in_words(j, 0.05, 0.5).find("infeasible in "), std::string::npos);
}

TEST(Simulation, WhyInWordsIsEmptyForACleanRun) {
  Scenario sc = base_scenario("idc");
  sc.sim.t_end_s = 0.5;
  const SimResult r = simulate(sc);
  ASSERT_EQ(r.status, RunStatus::Ok);
  EXPECT_EQ(r.metrics.td_first_infeasible_s, -1.0);
  EXPECT_FALSE(metrics_to_json(r).contains("td_first_infeasible_s"));
  EXPECT_EQ(why_in_words(r, sc.sim), "");
}

TEST(Scenario, BadFieldsNameTheFieldAndExpectation) {
  const std::string dir = CDPR_SOURCE_DIR "/studies/robots";
  auto expect_error = [&](const nlohmann::json& j, const std::string& needle) {
    try {
      scenario_from_json(j, "s.json", dir);
      ADD_FAILURE() << "no error for " << j.dump();
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  const nlohmann::json ok = {{"robot", "kntu_cdrpm.json"}};
  EXPECT_NO_THROW(scenario_from_json(ok, "s.json", dir));
  nlohmann::json j = ok;
  j["controller"] = {{"type", "pid"}};
  expect_error(j, "s.json: controller.type: expected one of \"joint\", \"workspace\"");
  j = ok;
  j["plant"] = {{"cable_modle", "massless"}};
  expect_error(j, "s.json: plant.cable_modle: unknown field");
  j = ok;
  j["simulator"] = {{"dt_s", -1.0}};
  expect_error(j, "s.json: simulator: dt_s: expected a positive step");
  j = ok;
  j["simulator"] = {{"control", {{"noise_length_m", 1e-6}}}};
  expect_error(j, "need \"mode\": \"sampled\"");
  j = ok;
  j["controller"] = {{"Kpw", {1, 2, 3}}};
  expect_error(j, "s.json: controller.Kpw: expected 6 numbers, got 3");
  j = ok;
  j["robot"] = "missing.json";
  expect_error(j, "missing.json: cannot open file");
}

}  // namespace
}  // namespace cdpr
