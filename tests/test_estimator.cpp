// The pose estimator of docs/MODEL.md §State estimation against its definitions:
//   the Tustin low-pass differentiator H(s) = w^2 s / (s^2 + 2 zeta w s + w^2): a ramp is read
//     at its exact slope after the transient, a constant acceleration a as a (t - 2 zeta / w),
//     and a sine at the bandwidth with the gain |H_d| = |H(j (2/T) tan(w T / 2))|, which tends
//     to |H(j w)| = w / (2 zeta) as w T -> 0;
//   forward kinematics in the loop: with exact lengths and the exact model the estimate is the
//     true pose and a run tracks as with true-pose feedback; a model with anchor errors biases
//     the estimate by the least-squares response J^+ (L_true - L_model); with length noise of
//     sigma the estimate error has the RMS sigma sqrt(trace (J^T J)^-1) and scales with sigma;
//     a failed solve holds the previous estimate;
//   bad scenario fields give errors naming the field and what was expected.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <complex>
#include <nlohmann/json.hpp>
#include <string>

#include "cdpr/io/scenario_json.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/estimator.hpp"
#include "cdpr/sim/simulation.hpp"

namespace cdpr {
namespace {

constexpr double kDeg = 180.0 / M_PI;

// H(s) of the differentiator at s.
std::complex<double> H(std::complex<double> s, double w, double zeta) {
  return w * w * s / (s * s + 2.0 * zeta * w * s + w * w);
}

// The steady-state amplitude of y_k over the last `n` samples at angular frequency w: the
// least-squares fit y = c s + d c over sin and cos (an integer number of periods not needed).
double amplitude(const std::vector<double>& y, double w, double T, std::size_t n) {
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  for (std::size_t k = y.size() - n; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * T;
    const Eigen::Vector2d phi(std::sin(w * t), std::cos(w * t));
    A += phi * phi.transpose();
    b += phi * y[k];
  }
  return A.ldlt().solve(b).norm();
}

TEST(Differentiator, RampGivesItsSlopeAfterTheTransient) {
  const double T = 1e-3;
  LowPassDifferentiator f(200.0, 0.7071, T);
  Vec6 v;
  v << 0.1, -0.25, 0.03, 1.5, -0.7, 0.02;
  // From rest: a transient, then exactly the slope (Tustin's (2/T)(z-1)/(z+1) is exact on a
  // ramp and H(0) / s = 1).
  f.reset(Vec6::Zero());
  Vec6 y = Vec6::Zero();
  for (int k = 0; k < 200; ++k) y = f.update(v * T);
  EXPECT_LT((y - v).cwiseAbs().maxCoeff(), 1e-12 * v.cwiseAbs().maxCoeff()) << y.transpose();
  // The transient is real: the first output is far from the slope.
  f.reset(Vec6::Zero());
  EXPECT_GT((f.update(v * T) - v).norm(), 0.1 * v.norm());
  // Started at the slope (the warm-free start), there is no transient at all.
  f.reset(v);
  for (int k = 0; k < 5; ++k) EXPECT_LT((f.update(v * T) - v).cwiseAbs().maxCoeff(), 1e-14) << k;
}

TEST(Differentiator, ConstantAccelerationLagsByTheGroupDelay) {
  // u = a t^2 / 2 gives y = a (t - 2 zeta / w) in the steady state: G(s) = H(s) / s =
  // 1 - (2 zeta / w) s + O(s^2), and the bilinear map agrees with s = ln(z) / T to second
  // order in (z - 1), so the discrete filter lags by the same delay.
  const double T = 1e-3, f_hz = 200.0, zeta = 0.7071, w = 2.0 * M_PI * f_hz;
  LowPassDifferentiator f(f_hz, zeta, T);
  f.reset(Vec6::Zero());
  const double a = 0.8;
  Vec6 y = Vec6::Zero();
  const int n = 400;
  for (int k = 1; k <= n; ++k) {
    const double t = k * T, tp = (k - 1) * T;
    y = f.update(Vec6::Constant(0.5 * a * (t * t - tp * tp)));
  }
  const double expected = a * (n * T - 2.0 * zeta / w);
  EXPECT_NEAR(y[0], expected, 1e-12 * a) << "lag " << (n * T - y[0] / a) << " s";
}

TEST(Differentiator, SineAtTheBandwidthHasTheGainOfH) {
  const double zeta = 0.7071, f_hz = 200.0, w = 2.0 * M_PI * f_hz, A = 1e-3;
  auto run = [&](double T, std::size_t n) {
    LowPassDifferentiator f(f_hz, zeta, T);
    // At the sine's initial slope: the transient is smaller, not absent (the filter's state
    // has no curvature).
    f.reset(Vec6::Constant(A * w));
    std::vector<double> y;
    for (std::size_t k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) * T;
      y.push_back(f.update(Vec6::Constant(A * (std::sin(w * t) - std::sin(w * (t - T)))))[3]);
    }
    return amplitude(y, w, T, n / 2);
  };
  // At 1 kHz: the discrete filter's exact gain, H at the warped frequency (2/T) tan(w T / 2).
  // After 0.5 s the transient (time constant 1 / (zeta w) = 1.1 ms) is gone.
  const double T = 1e-3;
  const double warped = 2.0 / T * std::tan(0.5 * w * T);
  const double gain_d = std::abs(H({0.0, warped}, w, zeta));
  EXPECT_NEAR(run(T, 1000), A * gain_d, 1e-9 * A * gain_d);
  // |H(j w)| = w / (2 zeta): the -3 dB point of the differentiator's gain w for zeta = 1/sqrt 2.
  const double gain = std::abs(H({0.0, w}, w, zeta));
  EXPECT_NEAR(gain, w / (2.0 * zeta), 1e-12 * gain);
  // The warp is large at 1 kHz (a 16 % higher frequency), and it goes as (w T)^2 / 12: at
  // 100 kHz the discrete gain is |H(j w)| to 1e-4 (|H| is flat in frequency at w for
  // zeta = 1/sqrt 2, so even less).
  EXPECT_GT(std::abs(gain_d - gain), 1e-3 * gain);
  EXPECT_NEAR(run(1e-5, 100000), A * gain, 1e-4 * A * gain);
}

Pose pose_at(const Trajectory& traj, double t) {
  Reference r;
  traj.evaluate(t, r);
  return r.pose;
}

// A scenario on the default robot: the helix or a hold, IDC or integrated.
Scenario scenario(const std::string& type, bool helix, double t_end) {
  Scenario sc;
  sc.plant_robot = std::make_shared<const RobotModel>(default_robot_params());
  sc.controller_robot = sc.plant_robot;
  sc.controller.type = type;
  Pose home;
  home.p_world = Vec3(0.05, -0.1, -0.1);
  home.R_world_platform = exp_so3(Vec3(0.02, -0.03, 0.05));
  if (helix)
    sc.trajectory = make_helix(HelixParams{});
  else
    sc.trajectory = make_hold(home, t_end);
  sc.sim.t_end_s = t_end;
  sc.sim.log_rate_hz = 0;
  return sc;
}

TEST(EstimatorInTheLoop, ExactLengthsReproduceTruePoseFeedback) {
  // Continuous control on the helix, cable inertia in the plant only (a tracking error of
  // 1e-7 m to see), exact lengths and model: the estimate is the true pose to the solver's
  // tolerance and the twist J^+ Ldot is exact, so the run is true-pose feedback's.
  Scenario sc = scenario("integrated", true, 1.5);
  const SimResult ref = simulate(sc);
  sc.sim.estimator = EstimatorKind::ForwardKinematics;
  const SimResult fk = simulate(sc);
  ASSERT_EQ(ref.status, RunStatus::Ok);
  ASSERT_EQ(fk.status, RunStatus::Ok) << fk.report();
  EXPECT_EQ(ref.estimator.calls, 0);
  const EstimatorStats& E = fk.estimator;
  EXPECT_EQ(E.calls, 4 * fk.steps + 1);  // every RK4 stage, and the command at the end
  EXPECT_EQ(E.failed, 0);
  EXPECT_EQ(E.inconsistent, 0);
  EXPECT_LT(E.max_position_m, 1e-9);
  EXPECT_LT(E.max_rotation_deg, 1e-9 * kDeg);
  EXPECT_GT(E.mean_iterations, 0.5);  // it did solve
  EXPECT_GT(E.mean_fk_us, 0.0);
  ASSERT_GT(ref.metrics.rms_position_m, 1e-8);  // an error to compare
  const Metrics &a = ref.metrics, &b = fk.metrics;
  EXPECT_NEAR(b.rms_position_m, a.rms_position_m, 1e-6 * a.rms_position_m);
  EXPECT_NEAR(b.max_position_m, a.max_position_m, 1e-6 * a.max_position_m);
  EXPECT_NEAR(b.rms_rotation_deg, a.rms_rotation_deg, 1e-6 * a.rms_rotation_deg);
  EXPECT_NEAR(b.max_rotation_deg, a.max_rotation_deg, 1e-6 * a.max_rotation_deg);
  EXPECT_NEAR(b.min_tension_N, a.min_tension_N, 1e-6 * a.min_tension_N);
}

TEST(EstimatorInTheLoop, SampledExactLengthsGiveTheTruePose) {
  // Sampled control: the pose is exact, the twist is the filter's (not exact), so only the
  // estimate error is an identity here.
  Scenario sc = scenario("idc", false, 0.2);
  sc.sim.sampled = true;
  sc.sim.rate_hz = 1000;
  sc.controller.Kpw << 1e4, 1e4, 1e4, 100, 100, 100;  // stable at 1 kHz (test_sim_features)
  sc.controller.Kvw << 1e3, 1e3, 1e3, 10, 10, 10;
  sc.sim.estimator = EstimatorKind::ForwardKinematics;
  const SimResult r = simulate(sc);
  ASSERT_EQ(r.status, RunStatus::Ok) << r.report();
  EXPECT_EQ(r.estimator.calls, 201);  // samples at 0, 1, ..., 200 ms
  EXPECT_EQ(r.estimator.failed, 0);
  EXPECT_LT(r.estimator.max_position_m, 1e-9);
  EXPECT_LT(r.estimator.max_rotation_deg, 1e-9 * kDeg);
}

// The least-squares response of the estimate to a length error dL at pose x: J^+ dL.
Vec6 least_squares(const RobotModel& model, const Pose& x, const VecM& dL) {
  KinematicsData kd(model);
  inverse_kinematics(model, x, kd);
  const Mat6 JtJ = kd.J.transpose() * kd.J;
  return JtJ.ldlt().solve(kd.J.transpose() * dL);
}

TEST(EstimatorInTheLoop, AnchorErrorBiasesTheEstimateByTheLeastSquaresResponse) {
  const RobotModel truth(default_robot_params());
  const RobotModel model(perturb_params(default_robot_params(), 1, 1, 1, 1e-3, 7));
  Scenario sc = scenario("idc", false, 0.3);
  sc.controller_robot = std::make_shared<const RobotModel>(model);
  const Pose x = pose_at(*sc.trajectory, 0.0);
  // FK on the model of the true lengths at x: to first order x + J^+ (L_true(x) - L_model(x)),
  // the model's kinematics at x; the second order is of the relative size of the rotation
  // bias itself (0.016 rad here), hence the 3 % band.
  const VecM dL = cable_lengths(truth, x) - cable_lengths(model, x);
  const Vec6 predicted = least_squares(model, x, dL);
  ASSERT_GT(predicted.head<3>().norm(), 1e-4);  // a bias to see (anchors off by 1 mm)
  SimOptions o;
  PoseEstimator est(model, o);
  Reference r0;
  r0.pose = x;
  est.reset(r0);
  Measurement y;
  y.L = cable_lengths(truth, x);
  y.Ldot = VecM::Zero(truth.num_cables());
  est.sample(y, x);
  const Vec6 bias = -pose_error(x, y.pose);  // estimate - truth
  EXPECT_LT((bias - predicted).norm(), 0.03 * predicted.norm())
      << "bias " << bias.transpose() << "\npredicted " << predicted.transpose();
  EXPECT_EQ(est.stats().inconsistent, 1);  // 1 mm anchors: no pose fits the lengths

  // In the loop (continuous control, IDC holding x): the estimate the controller sees is off
  // by the same bias, as the platform stays near x.
  sc.sim.estimator = EstimatorKind::ForwardKinematics;
  const SimResult run = simulate(sc);
  ASSERT_EQ(run.status, RunStatus::Ok) << run.report();
  const double p = predicted.head<3>().norm(), q = predicted.tail<3>().norm() * kDeg;
  EXPECT_GT(run.estimator.rms_position_m, 0.9 * p);
  EXPECT_LT(run.estimator.rms_position_m, 1.1 * p);
  EXPECT_GT(run.estimator.rms_rotation_deg, 0.9 * q);
  EXPECT_LT(run.estimator.rms_rotation_deg, 1.1 * q);
  EXPECT_EQ(run.estimator.failed, 0);
  // With the model's lengths (no anchor error) the same run has no bias: the bias is the model's.
  sc.controller_robot = sc.plant_robot;
  EXPECT_LT(simulate(sc).estimator.max_position_m, 1e-9);
}

TEST(EstimatorInTheLoop, NoiseErrorIsTheLeastSquaresGainTimesSigma) {
  // Independent length noise of sigma per cable: the least-squares estimate's error has the
  // covariance sigma^2 (J^T J)^-1, so its RMS position error is sigma sqrt(trace of the
  // position block). Over 500 samples of 3 axes the sample RMS is within a few % of it
  // (relative standard deviation ~ 1 / sqrt(2 * 1500) = 1.8 %, axes correlated: < 3 %); the
  // band of 15 % is five of those. The platform moves by micrometres (J stays J(x)).
  auto run = [](double sigma) {
    Scenario sc = scenario("idc", false, 0.5);
    sc.sim.sampled = true;
    sc.sim.rate_hz = 1000;
    sc.controller.Kpw << 1e4, 1e4, 1e4, 100, 100, 100;
    sc.controller.Kvw << 1e3, 1e3, 1e3, 10, 10, 10;
    sc.sim.estimator = EstimatorKind::ForwardKinematics;
    sc.sim.noise_length_m = sigma;
    return simulate(sc);
  };
  const RobotModel robot(default_robot_params());
  const Pose x = pose_at(*scenario("idc", false, 0.5).trajectory, 0.0);
  KinematicsData kd(robot);
  inverse_kinematics(robot, x, kd);
  const Mat6 cov = Mat6(kd.J.transpose() * kd.J).inverse();
  const double gain_p = std::sqrt(cov.topLeftCorner<3, 3>().trace());
  const double gain_r = std::sqrt(cov.bottomRightCorner<3, 3>().trace()) * kDeg;

  const SimResult lo = run(1e-6), hi = run(4e-6);
  for (const SimResult* r : {&lo, &hi}) {
    ASSERT_EQ(r->status, RunStatus::Ok) << r->report();
    EXPECT_EQ(r->estimator.failed, 0);
    EXPECT_EQ(r->estimator.calls, 501);
  }
  EXPECT_GT(lo.estimator.rms_position_m, 0.85 * gain_p * 1e-6);
  EXPECT_LT(lo.estimator.rms_position_m, 1.15 * gain_p * 1e-6);
  EXPECT_GT(lo.estimator.rms_rotation_deg, 0.85 * gain_r * 1e-6);
  EXPECT_LT(lo.estimator.rms_rotation_deg, 1.15 * gain_r * 1e-6);
  // The same seed draws the same normalised noise, so the error is linear in sigma: 4 times
  // the noise, 4 times the error, to first order (the closed loop moves the platform by
  // micrometres, which changes J by 1e-6 of itself).
  EXPECT_NEAR(hi.estimator.rms_position_m / lo.estimator.rms_position_m, 4.0, 0.04);
  EXPECT_NEAR(hi.estimator.rms_rotation_deg / lo.estimator.rms_rotation_deg, 4.0, 0.04);
}

TEST(EstimatorInTheLoop, AFailedSolveHoldsThePreviousEstimate) {
  const RobotModel robot(default_robot_params());
  SimOptions o;
  PoseEstimator est(robot, o);
  Reference r0;
  r0.pose.p_world = Vec3(0.1, 0.0, -0.1);
  est.reset(r0);
  Measurement y;
  y.L = cable_lengths(robot, r0.pose);
  est.sample(y, r0.pose);
  const Pose held = y.pose;
  y.L[2] = -1.0;  // no length: InvalidInput
  est.sample(y, r0.pose);
  EXPECT_EQ(y.pose.p_world, held.p_world);
  EXPECT_EQ(y.pose.R_world_platform, held.R_world_platform);
  EXPECT_EQ(y.twist, Vec6::Zero());  // the held pose did not move
  const EstimatorStats s = est.stats();
  EXPECT_EQ(s.calls, 2);
  EXPECT_EQ(s.failed, 1);
}

// --- the scenario fields ---------------------------------------------------------------------

nlohmann::json scenario_json(const nlohmann::json& control) {
  return {{"robot", std::string(CDPR_SOURCE_DIR) + "/studies/robots/kntu_cdrpm.json"},
          {"simulator", {{"control", control}}}};
}

std::string error_of(const nlohmann::json& control) {
  try {
    scenario_from_json(scenario_json(control), "scen.json", ".");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(EstimatorScenario, FieldsAreRead) {
  const Scenario sc = scenario_from_json(scenario_json({{"mode", "sampled"},
                                                        {"rate_hz", 2000},
                                                        {"estimator", "forward_kinematics"},
                                                        {"velocity_bandwidth_hz", 300},
                                                        {"velocity_damping", 0.9}}),
                                         "scen.json", ".");
  EXPECT_EQ(sc.sim.estimator, EstimatorKind::ForwardKinematics);
  EXPECT_EQ(sc.sim.velocity_bandwidth_hz, 300.0);
  EXPECT_EQ(sc.sim.velocity_damping, 0.9);
  const Scenario d = scenario_from_json(scenario_json({{"mode", "sampled"}}), "scen.json", ".");
  EXPECT_EQ(d.sim.estimator, EstimatorKind::TruePose);
  EXPECT_EQ(d.sim.velocity_bandwidth_hz, 200.0);
  EXPECT_EQ(d.sim.velocity_damping, 0.7071);
  // Continuous control has no Nyquist rate: any positive bandwidth is accepted (unused).
  EXPECT_EQ(error_of({{"estimator", "forward_kinematics"}, {"velocity_bandwidth_hz", 5000}}),
            "(accepted)");
}

TEST(EstimatorScenario, BadFieldsAreNamed) {
  auto expect = [](const nlohmann::json& control, std::initializer_list<const char*> parts) {
    const std::string what = error_of(control);
    for (const char* p : parts)
      EXPECT_NE(what.find(p), std::string::npos) << "\"" << p << "\" not in: " << what;
  };
  expect({{"estimator", "kalman"}}, {"scen.json", "simulator.control.estimator", "\"true_pose\"",
                                     "\"forward_kinematics\"", "got \"kalman\""});
  expect({{"estimator", "forward_kinematics"}, {"velocity_bandwidth_hz", 0}},
         {"scen.json", "control.velocity_bandwidth_hz", "expected a frequency in (0, 1e7] Hz",
          "got 0"});
  expect({{"velocity_bandwidth_hz", -5}}, {"control.velocity_bandwidth_hz", "got -5"});
  expect(
      {{"estimator", "forward_kinematics"}, {"velocity_damping", 0}},
      {"scen.json", "control.velocity_damping", "expected a damping ratio in (0, 100]", "got 0"});
  expect({{"velocity_damping", -0.5}}, {"control.velocity_damping", "got -0.5"});
  expect({{"mode", "sampled"},
          {"rate_hz", 1000},
          {"estimator", "forward_kinematics"},
          {"velocity_bandwidth_hz", 600}},
         {"scen.json", "control.velocity_bandwidth_hz", "Nyquist", "rate_hz / 2 = 500 Hz",
          "got 600 Hz"});
  // The default bandwidth (200 Hz) against a slow rate.
  expect({{"rate_hz", 300}, {"estimator", "forward_kinematics"}},
         {"control.velocity_bandwidth_hz", "150 Hz", "got 200 Hz"});
  expect({{"mode", "sampled"}, {"estimator", "forward_kinematics"}, {"noise_position_m", 1e-6}},
         {"scen.json", "control.noise_position_m", "\"true_pose\" only", "noise_length_m"});
  expect({{"mode", "sampled"}, {"estimator", "forward_kinematics"}, {"noise_rotation_rad", 1e-4}},
         {"control.noise_rotation_rad", "\"true_pose\" only"});
  // True-pose feedback keeps the pose noise and ignores the differentiator.
  EXPECT_EQ(error_of({{"mode", "sampled"}, {"rate_hz", 300}, {"noise_position_m", 1e-6}}),
            "(accepted)");
}

}  // namespace
}  // namespace cdpr
