// The linearised sampled-data analysis and the simulation's stability class, against analytic
// answers (derivations in core/src/sim/stability.cpp and docs/MODEL.md §Stability):
//  - a workspace PD on a rigid platform (massless cables, centre of mass at the origin,
//    isotropic inertia) decouples into six double integrators, each stable under ZOH for
//    T < min(2M/K_v, 2K_v/K_p) (M the mass or inertia of that DOF); with one sample of delay
//    and K_p T^2 small, for T < M/K_v;
//  - the continuous loop's eigenvalues are (-K_v +- sqrt(K_v^2 - 4 K_p M)) / (2M) per DOF, and
//    RK4 is stable for h |lambda| < 2.7853 on the negative real axis, 2 sqrt 2 on the
//    imaginary axis;
//  - simulations 5 % above and 5 % below the linear boundary are classed stable and not
//    stable, on the analytic case and on the paper's robot with cable inertia (not tuned on);
//  - the gain rule puts the gains a factor `margin` below the boundary;
//  - the plant step divides the control period: h = T / ceil(T / dt_s);
//  - the oscillation criterion: a workspace PD plus a force oscillating at a quarter of the
//    sample rate (bounded, all tensions positive) is a limit cycle for A > 0, stable for A = 0;
//  - simulator.linear_analysis reports the spectral radius that analyse_sampled computes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "cdpr/io/scenario_json.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cdpr/sim/stability.hpp"

namespace cdpr {
namespace {

// The default robot's platform: m = 5 kg, I = 0.033 kg m^2 (isotropic), centre of mass at the
// origin; massless cables, so the plant is exactly the rigid body.
Scenario rigid_pd(const Vec6& Kp, const Vec6& Kv, const std::string& type = "workspace") {
  Scenario sc;
  sc.plant_robot = std::make_shared<const RobotModel>(default_robot_params());
  sc.controller_robot = sc.plant_robot;
  sc.controller.type = type;
  sc.controller.Kpw = Kp;
  sc.controller.Kvw = Kv;
  sc.plant.cables = CableOptions{false, false};
  Pose home;
  home.p_world = Vec3(0.05, -0.1, -0.1);
  sc.trajectory = make_hold(home, 0.0);
  sc.sim.dt_s = 5e-5;
  return sc;
}

// The analytic ZOH boundary rate of the six decoupled DOF (the largest of the per-DOF ones).
double analytic_rate(const Vec6& Kp, const Vec6& Kv, double m, double I, double delay_factor) {
  double f = 0.0;
  for (int k = 0; k < 6; ++k) {
    const double M = k < 3 ? m : I;
    const double T = std::min(delay_factor * 2.0 * M / Kv[k], 2.0 * Kv[k] / Kp[k]);
    f = std::max(f, 1.0 / T);
  }
  return f;
}

StabilityOptions one_pose() {
  StabilityOptions o;
  o.poses = 1;
  return o;
}

TEST(Stability, ZohPdBoundaryMatchesTheAnalyticRate) {
  const RobotParams p = default_robot_params();
  const double m = p.mass_kg, I = p.inertia_kg_m2(0, 0);
  ASSERT_NEAR(p.inertia_kg_m2(1, 1), I, 1e-15);
  ASSERT_NEAR(p.inertia_kg_m2(2, 2), I, 1e-15);
  ASSERT_LT(p.com_platform_m.norm(), 1e-15);
  struct Case {
    Vec6 Kp, Kv;
  };
  Vec6 kp1, kv1, kp2, kv2, kp3, kv3;
  kp1 << 1e4, 1e4, 1e4, 1e4, 1e4, 1e4;  // the paper's gains: rotation damping binds (15.2 kHz)
  kv1 << 1e3, 1e3, 1e3, 1e3, 1e3, 1e3;
  kp2 << 1e4, 1e4, 1e4, 10, 10, 10;  // translation damping binds (100 Hz)
  kv2 << 1e3, 1e3, 1e3, 1, 1, 1;
  kp3 << 1e6, 1e6, 1e6, 1, 1, 1;  // the stiffness bound 2 K_v / K_p binds (50 kHz)
  kv3 << 10, 10, 10, 1, 1, 1;
  for (const Case& c : {Case{kp1, kv1}, Case{kp2, kv2}, Case{kp3, kv3}}) {
    const Scenario sc = rigid_pd(c.Kp, c.Kv);
    const double expect = analytic_rate(c.Kp, c.Kv, m, I, 1.0);
    const RateBoundary b = min_stable_rate(sc, one_pose());
    ASSERT_TRUE(b.found);
    EXPECT_NEAR(b.min_stable_rate_hz / expect, 1.0, 0.02) << "expected " << expect << " Hz";
    EXPECT_LT(b.above.spectral_radius, 1.0);
    EXPECT_GE(b.below.spectral_radius, 1.0);
  }
  // The unstable mode of the paper's gains leaves through z = -1: a rotation at Nyquist.
  const RateBoundary b = min_stable_rate(rigid_pd(kp1, kv1), one_pose());
  EXPECT_GE(b.below.dominant.dof, 3);
  EXPECT_NEAR(b.below.dominant.frequency_hz / (0.5 * b.below.rate_hz), 1.0, 0.02);
}

TEST(Stability, OneSampleDelayHalvesTheDampingBound) {
  const RobotParams p = default_robot_params();
  Vec6 kp, kv;
  kp << 10, 10, 10, 10, 10, 10;  // K_p T^2 negligible: pure damping, v' = v - (K_v T/M) v_old
  kv << 1e3, 1e3, 1e3, 1e3, 1e3, 1e3;
  Scenario sc = rigid_pd(kp, kv);
  sc.sim.delay_samples = 1;
  // z^2 - z + b = 0 has both roots inside the unit circle iff b = K_v T / M < 1.
  const double expect = analytic_rate(kp, kv, p.mass_kg, p.inertia_kg_m2(0, 0), 0.5);
  const RateBoundary b = min_stable_rate(sc, one_pose());
  ASSERT_TRUE(b.found);
  EXPECT_NEAR(b.min_stable_rate_hz / expect, 1.0, 0.02) << "expected " << expect << " Hz";
}

TEST(Stability, Rk4StabilityLimits) {
  EXPECT_NEAR(rk4_max_stable_step({-1.0, 0.0}), 2.785293563405282, 1e-9);
  EXPECT_NEAR(rk4_max_stable_step({0.0, -10.0}), 2.0 * std::sqrt(2.0) / 10.0, 1e-9);
  EXPECT_EQ(rk4_max_stable_step({0.5, 1.0}), 0.0);
  EXPECT_TRUE(std::isinf(rk4_max_stable_step({0.0, 0.0})));
}

TEST(Stability, ContinuousEigenvaluesOfThePdLoop) {
  const RobotParams p = default_robot_params();
  const double m = p.mass_kg, I = p.inertia_kg_m2(0, 0);
  const Vec6 kp = Vec6::Constant(1e4), kv = Vec6::Constant(1e3);
  const ContinuousAnalysis c = analyse_continuous(rigid_pd(kp, kv), one_pose());
  ASSERT_EQ(c.eigenvalues.size(), 12u);
  // Per DOF: lambda = (-K_v +- sqrt(K_v^2 - 4 K_p M)) / (2M), three times each (real roots).
  std::vector<double> expect;
  for (double M : {m, I})
    for (double s : {-1.0, 1.0})
      for (int k = 0; k < 3; ++k)
        expect.push_back((-1e3 + s * std::sqrt(1e6 - 4e4 * M)) / (2.0 * M));
  std::vector<double> got;
  for (const auto& l : c.eigenvalues) {
    EXPECT_NEAR(l.imag(), 0.0, 1e-6 * std::abs(l));
    got.push_back(l.real());
  }
  std::sort(expect.begin(), expect.end());
  std::sort(got.begin(), got.end());
  for (std::size_t i = 0; i < got.size(); ++i)
    EXPECT_NEAR(got[i] / expect[i], 1.0, 1e-5) << "eigenvalue " << i;
  const double fastest = -expect.front();
  EXPECT_NEAR(c.rk4_max_step_s * fastest, 2.785293563405282, 1e-4);
  EXPECT_LT(c.max_real_part, 0.0);
}

// Class of a 0.5 s hold run at `rate`, started slightly off the pose.
StabilityClass class_at(Scenario sc, double rate) {
  sc.sim.sampled = true;
  sc.sim.rate_hz = rate;
  sc.sim.t_end_s = 0.5;
  sc.sim.log_rate_hz = 0;
  sc.sim.offset_position_m = Vec3(3e-6, -4e-6, 5e-6);
  sc.sim.offset_rotation_rad = Vec3(-2e-6, 6e-6, 1e-6);
  return simulate(sc).stability.cls;
}

TEST(Stability, SimulatedClassFlipsAtTheLinearBoundary) {
  // The analytic case, at the analytic rate.
  const Vec6 kp = Vec6::Constant(1e4), kv = Vec6::Constant(1e3);
  const RobotParams p = default_robot_params();
  const double f = analytic_rate(kp, kv, p.mass_kg, p.inertia_kg_m2(0, 0), 1.0);
  EXPECT_EQ(class_at(rigid_pd(kp, kv), 1.05 * f), StabilityClass::Stable);
  EXPECT_NE(class_at(rigid_pd(kp, kv), 0.95 * f), StabilityClass::Stable);
  // The paper's robot with cable inertia, the joint loop and the cascade: at the linearised
  // boundary (no analytic rate here).
  for (const char* type : {"joint", "integrated", "idc"}) {
    Scenario sc = rigid_pd(kp, kv, type);
    sc.plant.cables = CableOptions{true, false};
    Pose pose;
    pose.p_world = Vec3(-0.2, 0.4, 0.1);
    pose.R_world_platform = exp_so3(Vec3(0.05, -0.1, 0.15));
    sc.trajectory = make_hold(pose, 0.0);
    const RateBoundary b = min_stable_rate(sc, one_pose());
    ASSERT_TRUE(b.found) << type;
    EXPECT_EQ(class_at(sc, 1.05 * b.min_stable_rate_hz), StabilityClass::Stable) << type;
    EXPECT_NE(class_at(sc, 0.95 * b.min_stable_rate_hz), StabilityClass::Stable) << type;
  }
}

TEST(Stability, GainRuleKeepsTheMargin) {
  Scenario sc = rigid_pd(Vec6::Constant(1e4), Vec6::Constant(1e3), "integrated");
  sc.plant.cables = CableOptions{true, false};
  const double rate = 2000.0, margin = 2.0;
  const double s = auto_gain_scale(sc, rate, margin, one_pose());
  ASSERT_GT(s, 0.0);
  ASSERT_LT(s, 1.0);  // the paper's gains are unstable at 2 kHz
  auto rho = [&](double scale) {
    StabilityOptions o = one_pose();
    o.gain_scale = scale;
    return analyse_sampled(sc, rate, o).spectral_radius;
  };
  EXPECT_LT(rho(s), 1.0);
  EXPECT_LT(rho(0.98 * margin * s), 1.0);  // s* = margin s, to the rule's 1 % tolerance
  EXPECT_GT(rho(1.03 * margin * s), 1.0);
  // A simulation with "auto" gains uses that scale and is stable.
  sc.controller.gain_scale_auto = true;
  sc.controller.gain_margin = margin;
  sc.sim.sampled = true;
  sc.sim.rate_hz = rate;
  sc.sim.t_end_s = 0.3;
  sc.sim.offset_position_m = Vec3(1e-4, 0, 0);
  const SimResult r = simulate(sc);
  EXPECT_NEAR(r.gain_scale, s, 1e-12);
  EXPECT_EQ(r.stability.cls, StabilityClass::Stable) << r.stability.reason;
}

TEST(Stability, PlantStepDividesTheControlPeriod) {
  Scenario sc = rigid_pd(Vec6::Constant(1e4), Vec6::Constant(10));
  sc.sim.sampled = true;
  sc.sim.t_end_s = 0.01;
  sc.sim.log_rate_hz = 0;
  sc.sim.offset_position_m = Vec3(1e-3, 0, 0);
  struct Case {
    double rate;
    int k;
  };
  for (const Case& c : {Case{1000, 20}, Case{3000, 7}, Case{50000, 1}, Case{100000, 1}}) {
    sc.sim.rate_hz = c.rate;
    const SimResult r = simulate(sc);
    EXPECT_EQ(r.substeps_per_sample, c.k) << c.rate;
    EXPECT_NEAR(r.plant_step_s * c.k * c.rate, 1.0, 1e-12) << c.rate;
  }
  // Two rates above 1/dt_s are two different runs (the plant step follows the period).
  sc.sim.rate_hz = 50000;
  const double e50 = simulate(sc).metrics.rms_position_m;
  sc.sim.rate_hz = 100000;
  const double e100 = simulate(sc).metrics.rms_position_m;
  EXPECT_NE(e50, e100);
}

// Workspace PD plus a force amplitude_N cos(pi k / 2) along x at sample k: an oscillation at a
// quarter of the sample rate. (At exactly the Nyquist frequency the ZOH double integrator has a
// zero, z = -1: the position at the samples would not move, only the velocity.)
class QuarterRate final : public Controller {
 public:
  QuarterRate(const RobotModel& m, const ControllerConfig& c)
      : Controller(m, c), amplitude_(c.options.number("amplitude_N")) {}
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    begin_step(y, ref, true);
    Vec6 F = gravity_wrench(y, ref, true);
    add_workspace_pd(y, ref, F);
    static const double pattern[4] = {1.0, 0.0, -1.0, 0.0};
    F[0] += amplitude_ * pattern[k_++ % 4];
    distribute(F);
    return finish();
  }
  void reset() override { k_ = 0; }

 private:
  double amplitude_;
  unsigned k_ = 0;
};

TEST(Stability, HighFrequencyOscillationIsALimitCycle) {
  static const bool registered = [] {
    ControllerEntry e;
    e.name = "test_quarter_rate";
    e.description = "workspace PD plus a force oscillating at a quarter of the sample rate";
    e.options = {{"amplitude_N", OptionValue::of_number(0.0), "force amplitude, N"}};
    e.make = [](const RobotModel& m, const ControllerConfig& c) {
      return std::unique_ptr<Controller>(new QuarterRate(m, c));
    };
    controller_registry().add(e);
    return true;
  }();
  ASSERT_TRUE(registered);
  // Gains stable at 1 kHz with fast poles (translation a = 0.01, b = 0.4; rotation K_v/(2I) =
  // 150 Hz), so the start-up transient is gone before the tail.
  Vec6 kp, kv;
  kp << 1e5, 1e5, 1e5, 100, 100, 100;
  kv << 2000, 2000, 2000, 10, 10, 10;
  Scenario sc = rigid_pd(kp, kv, "test_quarter_rate");
  sc.sim.sampled = true;
  sc.sim.rate_hz = 1000;
  sc.sim.t_end_s = 0.4;
  sc.sim.log_rate_hz = 0;
  for (double a : {0.0, 1.0}) {
    sc.controller.options.set("amplitude_N", OptionValue::of_number(a));
    const SimResult r = simulate(sc);
    EXPECT_GT(r.stability.tail_min_tension_N, 0.0);  // not the slack criterion
    if (a == 0.0) {
      EXPECT_EQ(r.stability.cls, StabilityClass::Stable) << r.stability.reason;
    } else {
      EXPECT_EQ(r.stability.cls, StabilityClass::LimitCycle);
      // A sinusoid at f_s/4: the second difference is 2 - 2 cos(pi/2) = 2 times the signal.
      EXPECT_NEAR(r.stability.oscillation_position, 2.0, 0.1);
      EXPECT_NE(r.stability.reason.find("oscillation"), std::string::npos) << r.stability.reason;
    }
  }
}

TEST(Stability, LinearAnalysisInARun) {
  Scenario sc = rigid_pd(Vec6::Constant(1e4), Vec6::Constant(1e3), "integrated");
  sc.plant.cables = CableOptions{true, false};
  sc.controller.gain_scale = 0.05;
  sc.sim.sampled = true;
  sc.sim.rate_hz = 2000;
  sc.sim.t_end_s = 0.05;
  sc.sim.linear_analysis = true;
  const SimResult r = simulate(sc);
  EXPECT_DOUBLE_EQ(r.spectral_radius, analyse_sampled(sc, 2000).spectral_radius);
  sc.sim.sampled = false;
  EXPECT_TRUE(std::isnan(simulate(sc).spectral_radius));
}

// A scenario JSON with the simulator block `sim` and controller fields `ctrl`.
nlohmann::json scenario_json(const nlohmann::json& sim, const nlohmann::json& ctrl = {}) {
  nlohmann::json c = {{"type", "idc"}};
  for (auto it = ctrl.begin(); it != ctrl.end(); ++it) c[it.key()] = it.value();
  return {{"robot", std::string(CDPR_SOURCE_DIR) + "/studies/robots/kntu_cdrpm.json"},
          {"controller", c},
          {"trajectory", {{"type", "helix"}}},
          {"simulator", sim}};
}

void expect_config_error(const nlohmann::json& j, const std::string& field) {
  try {
    scenario_from_json(j, "bad.json", ".");
    ADD_FAILURE() << "accepted: " << j.dump();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
  }
}

void expect_sim_error(const Scenario& sc, const std::string& field) {
  try {
    simulate(sc);
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(Stability, BadRatesGainsAndDelaysAreNamed) {
  expect_config_error(scenario_json({{"control", {{"mode", "sampled"}, {"rate_hz", 0}}}}),
                      "rate_hz");
  expect_config_error(scenario_json({{"control", {{"mode", "sampled"}, {"rate_hz", -5}}}}),
                      "rate_hz");
  expect_config_error(scenario_json({{"control", {{"rate_hz", 2e7}}}}), "rate_hz");
  expect_config_error(scenario_json({{"control", {{"rate_hz", "fast"}}}}), "rate_hz");
  expect_config_error(
      scenario_json({{"control", {{"mode", "sampled"}, {"rate_hz", "continuous"}}}}), "rate_hz");
  expect_config_error(scenario_json({{"dt_s", 1e-9}}), "dt_s");
  expect_config_error(scenario_json({{"control", {{"rate_hz", 1000}, {"delay_samples", -1}}}}),
                      "delay_samples");
  expect_config_error(scenario_json({{"control", {{"delay_samples", 1}}}}), "delay_samples");
  expect_config_error(scenario_json({}, {{"Kpw", -1}}), "Kpw");
  expect_config_error(scenario_json({}, {{"Kvj", -1}}), "Kvj");
  expect_config_error(scenario_json({}, {{"gain_scale", 0}}), "gain_scale");
  expect_config_error(scenario_json({}, {{"gain_scale", "fast"}}), "gain_scale");
  expect_config_error(scenario_json({}, {{"gain_margin", 0.5}}), "gain_margin");
  // "continuous" is a mode; a rate alone means sampled.
  const Scenario c =
      scenario_from_json(scenario_json({{"control", {{"rate_hz", "continuous"}}}}), "ok.json", ".");
  EXPECT_FALSE(c.sim.sampled);
  const Scenario s =
      scenario_from_json(scenario_json({{"control", {{"rate_hz", 2000}}}}), "ok.json", ".");
  EXPECT_TRUE(s.sim.sampled);
  EXPECT_EQ(s.sim.rate_hz, 2000);
  // Step counts out of any integer's range are refused before a cast (no undefined behaviour),
  // and a log interval longer than the run logs its first and last step.
  Scenario big = rigid_pd(Vec6::Constant(1e4), Vec6::Constant(1e3));
  big.sim.t_end_s = 1e300;
  expect_sim_error(big, "t_end_s");
  big.sim.t_end_s = 0.01;
  big.sim.sampled = true;
  big.sim.rate_hz = 1e-300;
  expect_sim_error(big, "rate_hz");
  big.sim.sampled = false;
  big.sim.log_rate_hz = 1e-300;
  EXPECT_EQ(simulate(big).log.size(), 2u);
  StabilityOptions o;
  EXPECT_THROW(analyse_sampled(s, 0.0, o), ConfigError);
  EXPECT_THROW(analyse_sampled(s, 1e8, o), ConfigError);
}

// The ends of `cdpr stability`'s ranges (docs/INPUT_LIMITS.md): rates 1 Hz and 1 MHz,
// gain scales 1e-6 and 1e3, on the paper's robot with cable inertia under the joint loop
// (the stiffest of the four). Every spectral radius there is a finite number (1e3 is unstable
// at every rate; 1e-6 at 1 MHz is within 1e-6 of 1). A rate whose period is more than 1e8
// plant steps is refused, not cast out of an int's range.
TEST(Stability, RangeEndsGiveFiniteSpectralRadii) {
  Scenario sc = rigid_pd(Vec6::Constant(1e4), Vec6::Constant(1e3), "joint");
  sc.plant.cables = CableOptions{true, false};
  for (const double scale : {1e-6, 1e3}) {
    StabilityOptions o = one_pose();
    o.gain_scale = scale;
    for (const double rate : {1.0, 1e6}) {
      const SampledAnalysis a = analyse_sampled(sc, rate, o);
      EXPECT_TRUE(std::isfinite(a.spectral_radius)) << scale << " x at " << rate << " Hz";
      EXPECT_GT(a.spectral_radius, 0.0) << scale << " x at " << rate << " Hz";
    }
    EXPECT_GT(analyse_sampled(sc, 1e6, o).spectral_radius, scale > 1 ? 1.0 : 1.0 - 1e-5);
  }
  EXPECT_GT(analyse_sampled(sc, 1.0, one_pose()).spectral_radius, 1.0);
  try {
    analyse_sampled(sc, 1e-5, one_pose());
    ADD_FAILURE() << "1e-5 Hz: 2e9 plant steps a period accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("1e8 plant steps"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cdpr
