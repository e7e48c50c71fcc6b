// The controllers beyond the paper (docs/MODEL.md §Controllers beyond the paper): each against
// an identity or an analytic answer.
//  - idc + joint_loop is the paper's integrated controller, bit for bit;
//  - IDC's steady error under a constant wrench is -K_pw^-1 w_d (statics), integral action
//    removes it;
//  - the momentum observer estimates a constant wrench, and its pole check refuses a bandwidth
//    beyond the Euler limit 1/(pi T);
//  - the adaptive law: with persistent excitation the parameters converge, and
//    V = s^T M_C s / 2 + theta~^T Gamma^-1 theta~ / 2 does not increase.
#include <gtest/gtest.h>

#include <cmath>

#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/plant.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/simulation.hpp"

namespace cdpr {
namespace {

Scenario hold_scenario(const std::string& type, const Vec6& w_d) {
  Scenario sc;
  sc.plant_robot = std::make_shared<const RobotModel>(default_robot_params());
  sc.controller_robot = sc.plant_robot;
  sc.controller.type = type;
  Pose home;
  home.p_world = Vec3(0.0, 0.0, -0.1);
  sc.trajectory = make_hold(home, 3.0);
  sc.plant.cables = CableOptions{};  // massless: the controller's model is exact
  sc.plant.disturbance.type = "constant";
  sc.plant.disturbance.options.set("amplitude", OptionValue::of_vec6(w_d));
  sc.sim.t_end_s = 3.0;
  sc.sim.log_rate_hz = 10;
  return sc;
}

const Vec6 kWrench = (Vec6() << 4.0, -3.0, 2.0, 0.1, -0.2, 0.15).finished();

TEST(RobustControllers, IdcWithTheJointLoopIsTheIntegratedController) {
  Scenario a = hold_scenario("integrated", Vec6::Zero());
  a.trajectory = make_helix(HelixParams{});
  a.sim.t_end_s = -1;
  a.plant.cables = CableOptions{true, false};  // cable inertia: a real error to track
  Scenario b = a;
  b.controller.type = "idc";
  b.controller.joint_loop = true;
  const SimResult ra = simulate(a), rb = simulate(b);
  ASSERT_EQ(ra.status, RunStatus::Ok);
  EXPECT_GT(ra.metrics.max_position_m, 1e-7);
  EXPECT_EQ(ra.metrics.rms_position_m, rb.metrics.rms_position_m);
  EXPECT_EQ(ra.metrics.max_rotation_deg, rb.metrics.max_rotation_deg);
  EXPECT_EQ(ra.metrics.min_tension_N, rb.metrics.min_tension_N);
}

TEST(RobustControllers, IdcSteadyErrorIsTheStaticsAndIntegralActionRemovesIt) {
  // At rest with an exact model W t = G + K_pw e, and the plant balances W t + w_d = G: so
  // e = -K_pw^-1 w_d (the rotation error is the rotation vector, to first order in it).
  const SimResult idc = simulate(hold_scenario("idc", kWrench));
  ASSERT_EQ(idc.status, RunStatus::Ok);
  const Vec6 expected = -kWrench / 1e4;
  const Vec6 e_idc = idc.log.back().error;
  for (int a = 0; a < 6; ++a) EXPECT_NEAR(e_idc[a], expected[a], 1e-3 * std::abs(expected[a]));
  // K_iw = 1e5 puts the slow pole near -K_i/K_p = -10 1/s: after 3 s e^-30 of the error is left.
  const SimResult pid = simulate(hold_scenario("idc_integral", kWrench));
  ASSERT_EQ(pid.status, RunStatus::Ok);
  const Vec6 e_pid = pid.log.back().error;
  EXPECT_LT(e_pid.head<3>().norm(), 1e-6 * expected.head<3>().norm());
  EXPECT_LT(e_pid.tail<3>().norm(), 1e-6 * expected.tail<3>().norm());
}

TEST(RobustControllers, IntegralGainBeyondRouthIsRefused) {
  // m s^3 + K_v s^2 + K_p s + K_i: stable iff K_i < K_p K_v / m = 1e4 1e3 / 5 = 2e6.
  Scenario sc = hold_scenario("idc_integral", kWrench);
  sc.controller.options.set("Kiw", OptionValue::of_vec6(Vec6::Constant(3e6)));
  try {
    simulate(sc);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("Kiw"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2e+06"), std::string::npos) << e.what();
  }
  sc.controller.options.set("Kiw", OptionValue::of_vec6(Vec6::Constant(-1.0)));
  std::string why;
  EXPECT_FALSE(sc.controller.validate(&why));
  EXPECT_NE(why.find("Kiw"), std::string::npos) << why;
}

// Runs `ctrl` on `robot` (massless cables) along `traj`, sampled every T with one RK4 step per
// sample, under the constant wrench w_d; calls at(t, x) after each sample's command.
template <class F>
void run_sampled(Controller& ctrl, const RobotModel& robot, const Trajectory& traj,
                 const PlantState& s0, const Vec6& w_d, double T, double t_end, F&& at) {
  const Plant plant(robot, CableOptions{});
  DynamicsData dyn(robot);
  KinematicsData kin(robot);
  StateVec x = pack(s0);
  Measurement y;
  Reference ref;
  const long n = std::lround(t_end / T);
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * T;
    const PlantState s = unpack(x);
    y.pose = s.pose();
    y.twist = s.twist();
    inverse_kinematics(robot, y.pose, kin);
    y.L = kin.L;
    y.Ldot = kin.J * y.twist;
    traj.evaluate(t, ref);
    ref.t_s = t;
    const VecM u = ctrl.compute(y, ref).tensions_N.cwiseMax(0.0);
    at(t, x, ref);
    auto rhs = [&](double, const StateVec& xs, StateVec& dx) {
      plant.derivative(xs, u, w_d, dyn, dx);
    };
    rk4_step(x, t, T, rhs);
  }
}

TEST(RobustControllers, MomentumObserverEstimatesAConstantWrenchTo1Percent) {
  // pdot = u + d at the centre of mass holds exactly, so for a constant d the observer error
  // decays as s^2 + l1 s + l2 (both poles at -2 pi 20 Hz): after 1 s nothing of it is left but
  // the discretisation's O(T) bias. An offset centre of mass exercises the moment transfer.
  RobotParams p = default_robot_params();
  p.com_platform_m = Vec3(0.01, -0.02, 0.015);
  const RobotModel robot(p);
  ControllerConfig cfg;
  cfg.type = "idc_eso";
  const auto ctrl = make_controller(robot, cfg);
  Pose home;
  home.p_world = Vec3(0.0, 0.0, -0.1);
  const auto hold = make_hold(home, 1.0);
  Vec6 d_hat = Vec6::Zero();
  Vec6 e_end = Vec6::Zero();
  // 50 kHz: the rotation axes' damping K_vw T / I must stay below 2 (sampled-PD stability).
  run_sampled(*ctrl, robot, *hold, PlantState::at_rest(home), kWrench, 2e-5, 1.0,
              [&](double, const StateVec& x, const Reference& ref) {
                d_hat = ctrl->internal_state().tail<6>();
                e_end = pose_error(ref.pose, unpack(x).pose());
              });
  for (int a = 0; a < 6; ++a)
    EXPECT_NEAR(d_hat[a], kWrench[a], 0.01 * std::abs(kWrench[a])) << "axis " << a;
  // Compensated, the disturbance leaves no steady error (IDC's would be |w_d| / K_pw ~ 5e-4 m).
  EXPECT_LT(e_end.head<3>().norm(), 1e-6);
}

TEST(RobustControllers, ObserverPolesAreChecked) {
  // With l1 = 2 w, l2 = w^2 the discrete error has a double pole at 1 - w T: at 1 kHz it leaves
  // the unit circle above 1/(pi T) = 318 Hz.
  Scenario sc = hold_scenario("idc_eso", kWrench);
  sc.sim.t_end_s = 0.1;
  sc.sim.sampled = true;
  sc.sim.rate_hz = 1000;
  sc.controller.gain_scale_auto = true;  // the PD stable at 1 kHz; the test is the observer
  sc.controller.options.set("observer_bandwidth_hz", OptionValue::of_number(300.0));
  EXPECT_EQ(simulate(sc).status, RunStatus::Ok);
  sc.controller.options.set("observer_bandwidth_hz", OptionValue::of_number(400.0));
  try {
    simulate(sc);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("observer_bandwidth_hz"), std::string::npos) << m;
    // |1 - 2 pi 400 1e-3| = 1.513
    EXPECT_NE(m.find("|z| = 1.51"), std::string::npos) << m;
  }
  std::string why;
  sc.controller.options.set("observer_bandwidth_hz", OptionValue::of_number(0.0));
  EXPECT_FALSE(sc.controller.validate(&why));
  EXPECT_NE(why.find("observer_bandwidth_hz"), std::string::npos) << why;
  sc.controller.options.set("observer_bandwidth_hz", OptionValue::of_number(20.0));
  sc.controller.options.set("observer_l1", OptionValue::of_number(-5.0));
  sc.controller.options.set("observer_l2", OptionValue::of_number(100.0));
  EXPECT_FALSE(sc.controller.validate(&why));
  EXPECT_NE(why.find("observer_l1"), std::string::npos) << why;
  EXPECT_NE(why.find("left half plane"), std::string::npos) << why;
}

// R(t) = exp(alpha a1) exp(beta a2) and a multi-sine position: w = alphadot a1 + betadot R1 a2,
// wdot = alphaddot a1 + betaddot R1 a2 + alphadot betadot a1 x R1 a2 in closed form; R1 a2
// sweeps a cone, so the body-frame accelerations excite every inertia entry.
class ExcitingTrajectory final : public Trajectory {
 public:
  void evaluate(double t, Reference& out) const override {
    const Vec3 a1 = Vec3(0.0, 0.0, 1.0), a2 = Vec3(0.8, -0.6, 0.0);
    const double A = 0.2, wa = 2.1, B = 0.2, wb = 3.3;
    const double al = A * std::sin(wa * t), ald = A * wa * std::cos(wa * t),
                 aldd = -A * wa * wa * std::sin(wa * t);
    const double be = B * std::sin(wb * t), bed = B * wb * std::cos(wb * t),
                 bedd = -B * wb * wb * std::sin(wb * t);
    const Mat3 R1 = exp_so3(al * a1);
    const Vec3 b = R1 * a2;
    out.pose.R_world_platform = R1 * exp_so3(be * a2);
    out.twist.tail<3>() = ald * a1 + bed * b;
    out.accel.tail<3>() = aldd * a1 + bedd * b + ald * bed * a1.cross(b);
    const Vec3 amp(0.05, 0.04, 0.03), fr(1.7, 2.3, 2.9);
    for (int i = 0; i < 3; ++i) {
      out.pose.p_world[i] = (i == 2 ? -0.1 : 0.0) + amp[i] * std::sin(fr[i] * t);
      out.twist[i] = amp[i] * fr[i] * std::cos(fr[i] * t);
      out.accel[i] = -amp[i] * fr[i] * fr[i] * std::sin(fr[i] * t);
    }
  }
  double duration_s() const override { return 1e9; }
  std::string describe() const override { return "exciting"; }
};

TEST(RobustControllers, AdaptiveParametersConvergeAndLyapunovDoesNotIncrease) {
  // The plant: heavier, anisotropic, with products of inertia and an offset centre of mass
  // (known to the controller). The controller starts from the default robot's 5 kg, 0.033 I.
  RobotParams truth_p = default_robot_params();
  truth_p.com_platform_m = Vec3(0.005, -0.004, 0.01);
  truth_p.mass_kg = 6.2;
  truth_p.inertia_kg_m2 << 0.045, 0.003, -0.002, 0.003, 0.030, 0.001, -0.002, 0.001, 0.052;
  const RobotModel truth(truth_p);
  RobotParams model_p = default_robot_params();
  model_p.com_platform_m = truth_p.com_platform_m;
  const RobotModel model(model_p);
  ControllerConfig cfg;
  cfg.type = "adaptive";
  cfg.options.set("adaptation_gain_mass", OptionValue::of_number(5.0));
  // The parameter error decays at about Gamma |Y|^2 / K_vw: |Y_m| ~ g and |Y_I| ~ 0.5 rad/s^2
  // here, so these gains give rates near 0.5 and 1 per second.
  cfg.options.set("adaptation_gain_inertia", OptionValue::of_number(1e4));
  const auto ctrl = make_controller(model, cfg);
  const ExcitingTrajectory traj;
  Reference r0;
  traj.evaluate(0.0, r0);
  PlantState s0 = PlantState::at_rest(r0.pose);
  s0.v_world = r0.twist.head<3>();
  s0.w_world = r0.twist.tail<3>();
  const Mat3& I = truth_p.inertia_kg_m2;
  Eigen::Matrix<double, 7, 1> theta_true, gamma;
  theta_true << truth_p.mass_kg, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2);
  gamma << 5.0, 1e4, 1e4, 1e4, 1e4, 1e4, 1e4;
  const Vec6 Lambda = cfg.Kpw.cwiseQuotient(cfg.Kvw);
  // V from the true state and the law's theta^: s = T (xdot - xdot_d - Lambda e) at C.
  auto V = [&](const StateVec& x, const Reference& ref, const Eigen::VectorXd& th) {
    const PlantState s = unpack(x);
    const Mat3 R = s.pose().R_world_platform;
    const Vec3 r = R * truth_p.com_platform_m;
    Vec6 sg = s.twist() - ref.twist - Lambda.cwiseProduct(pose_error(ref.pose, s.pose()));
    sg.head<3>() -= r.cross(sg.tail<3>());
    const Mat3 Iw = R * I * R.transpose();
    const double kin =
        0.5 * (truth_p.mass_kg * sg.head<3>().squaredNorm() + sg.tail<3>().dot(Iw * sg.tail<3>()));
    const Eigen::Matrix<double, 7, 1> d = th.head<7>() - theta_true;
    return kin + 0.5 * d.cwiseQuotient(gamma).dot(d);
  };
  double V0 = -1, Vprev = 0, worst_rise = 0;
  Eigen::VectorXd theta_end;
  // 40 kHz: the sampled law departs from the continuous V-dot = -s^T K s by O(T).
  run_sampled(*ctrl, truth, traj, s0, Vec6::Zero(), 2.5e-5, 45.0,
              [&](double, const StateVec& x, const Reference& ref) {
                const double v = V(x, ref, ctrl->internal_state());
                if (V0 < 0) V0 = Vprev = v;
                worst_rise = std::max(worst_rise, v - Vprev);
                Vprev = v;
                theta_end = ctrl->internal_state();
              });
  EXPECT_LT(worst_rise, 1e-6 * V0);
  EXPECT_LT(Vprev, 1e-2 * V0);
  EXPECT_NEAR(theta_end[0], theta_true[0], 0.01 * theta_true[0]);
  for (int k = 1; k < 7; ++k)
    EXPECT_NEAR(theta_end[k], theta_true[k], 0.02 * theta_true.segment<3>(1).maxCoeff())
        << "inertia entry " << k;
}

TEST(RobustControllers, AdaptationGainsAreChecked) {
  ControllerConfig cfg;
  cfg.type = "adaptive";
  std::string why;
  EXPECT_TRUE(cfg.validate(&why)) << why;
  cfg.options.set("adaptation_gain_mass", OptionValue::of_number(-1.0));
  EXPECT_FALSE(cfg.validate(&why));
  EXPECT_NE(why.find("adaptation_gain_mass"), std::string::npos) << why;
  cfg.options = OptionValues();
  cfg.options.set("adaptation_gain_inertia", OptionValue::of_number(-0.1));
  EXPECT_FALSE(cfg.validate(&why));
  EXPECT_NE(why.find("adaptation_gain_inertia"), std::string::npos) << why;
  cfg.options = OptionValues();
  cfg.options.set("parameter_bound_factor", OptionValue::of_number(1.0));
  EXPECT_FALSE(cfg.validate(&why));
  EXPECT_NE(why.find("parameter_bound_factor"), std::string::npos) << why;
}

}  // namespace
}  // namespace cdpr
