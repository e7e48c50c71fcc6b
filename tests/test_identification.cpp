// Identification and calibration (issue 7): exact recovery from consistent data, 3-sigma
// coverage under seeded noise, robust loss against outliers, degenerate excitations named,
// bad logs rejected with clear messages, and the "identified" controller model.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "cdpr/ident/identification.hpp"
#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/ident_csv.hpp"
#include "cdpr/io/ident_json.hpp"
#include "cdpr/io/json_view.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/io/sim_output.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/sim/simulation.hpp"
#include "test_util.hpp"

namespace cdpr {
namespace {

// A "true" robot unlike the nominal one: offset centre of mass, full inertia tensor.
RobotParams truth_params() {
  RobotParams p = default_robot_params();
  p.mass_kg = 5.3;
  p.com_platform_m = Vec3(0.012, -0.008, 0.02);
  p.inertia_kg_m2 << 0.036, 0.002, -0.001, 0.002, 0.031, 0.0015, -0.001, 0.0015, 0.029;
  p.cable_density_kg_per_m = 0.007;
  return p;
}

const Vec6 kBias = (Vec6() << 1.5, -2.0, 3.0, 0.2, -0.1, 0.15).finished();

std::shared_ptr<const Trajectory> excitation(const RobotModel& robot, bool translation_only,
                                             double duration_s = 8.0) {
  ExcitationOptions eo;
  eo.duration_s = duration_s;
  eo.translation_only = translation_only;
  eo.base_frequency_hz = 0.25;
  return make_excitation(robot, eo).trajectory;
}

double truth_value(const RobotParams& p, const std::string& name) {
  if (name == "mass_kg") return p.mass_kg;
  if (name == "com_x_m") return p.com_platform_m.x();
  if (name == "com_y_m") return p.com_platform_m.y();
  if (name == "com_z_m") return p.com_platform_m.z();
  if (name == "Ixx_kg_m2") return p.inertia_kg_m2(0, 0);
  if (name == "Iyy_kg_m2") return p.inertia_kg_m2(1, 1);
  if (name == "Izz_kg_m2") return p.inertia_kg_m2(2, 2);
  if (name == "Ixy_kg_m2") return p.inertia_kg_m2(0, 1);
  if (name == "Ixz_kg_m2") return p.inertia_kg_m2(0, 2);
  if (name == "Iyz_kg_m2") return p.inertia_kg_m2(1, 2);
  if (name == "cable_density_kg_per_m") return p.cable_density_kg_per_m;
  const char* b[6] = {"bias_fx_N",  "bias_fy_N",  "bias_fz_N",
                      "bias_nx_Nm", "bias_ny_Nm", "bias_nz_Nm"};
  for (int k = 0; k < 6; ++k)
    if (name == b[k]) return kBias[k];
  ADD_FAILURE() << "unknown parameter " << name;
  return 0.0;
}

TEST(Identification, SynthesizedTensionsReproduceTheWrench) {
  const RobotModel truth(truth_params());
  const CableOptions cables{true, false};
  const auto traj = excitation(truth, false);
  const auto samples = synthesize_dynamics(truth, cables, *traj, 20.0, kBias);
  DynamicsData d(truth);
  for (const auto& s : samples) {
    compute_dynamics(truth, cables, s.pose, s.twist, d);
    const Vec6 lhs = inverse_dynamics(d, s.accel);
    const Vec6 rhs = -(d.kin.J.transpose() * s.tensions_N) + kBias;
    EXPECT_LT((lhs - rhs).norm(), 1e-9 * (1.0 + lhs.norm()));
  }
}

TEST(Identification, NoiseFreeDynamicsRecoversTruthTo1e6) {
  const RobotModel truth(truth_params());
  const RobotModel nominal(default_robot_params());
  const CableOptions cables{true, false};
  const auto traj = excitation(truth, false);
  const auto samples = synthesize_dynamics(truth, cables, *traj, 100.0, kBias);
  DynIdOptions o;
  o.cables = cables;
  o.fit_bias = true;
  const IdResult r = identify_dynamics(nominal, samples, o);
  ASSERT_TRUE(r.success) << r.message;
  ASSERT_EQ(r.estimates.size(), 17u);
  EXPECT_TRUE(r.identifiability.unidentifiable.empty());
  EXPECT_TRUE(std::isfinite(r.identifiability.condition_number));
  for (const auto& e : r.estimates) {
    const double t = truth_value(truth.params(), e.name);
    EXPECT_LE(std::abs(e.value - t), 1e-6 * std::abs(t)) << e.name << " " << e.value;
  }
  // The identified inertia is symmetric positive definite by construction.
  const Mat3 I = r.params.inertia_kg_m2;
  EXPECT_EQ((I - I.transpose()).norm(), 0.0);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat3>(I).eigenvalues().minCoeff(), 0.0);
}

TEST(Identification, NoisyTensionsEstimatesWithin3SigmaOver99Percent) {
  const RobotModel truth(truth_params());
  const RobotModel nominal(default_robot_params());
  const CableOptions cables{true, false};
  const auto traj = excitation(truth, false);
  const auto clean = synthesize_dynamics(truth, cables, *traj, 100.0, kBias);
  const double sigma = 0.5;  // N
  DynIdOptions o;
  o.cables = cables;
  o.fit_bias = true;
  o.tension_sigma_N = sigma;
  int inside = 0, total = 0;
  double chi2_sum = 0.0;
  const int seeds = 20;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    std::normal_distribution<double> noise(0.0, sigma);
    auto samples = clean;
    for (auto& s : samples)
      for (int i = 0; i < s.tensions_N.size(); ++i) s.tensions_N[i] += noise(rng);
    const IdResult r = identify_dynamics(nominal, samples, o);
    ASSERT_TRUE(r.success);
    ASSERT_TRUE(r.covariance_ok);
    chi2_sum += r.reduced_chi2;
    for (const auto& e : r.estimates) {
      ++total;
      if (std::abs(e.value - truth_value(truth.params(), e.name)) <= 3.0 * e.sigma) ++inside;
    }
  }
  EXPECT_GE(inside, static_cast<int>(std::ceil(0.99 * total))) << inside << " / " << total;
  // The whitening is the noise's own covariance: the reduced chi-square is 1 on average.
  EXPECT_NEAR(chi2_sum / seeds, 1.0, 0.05);
}

TEST(Identification, RobustLossRejectsTensionOutliers) {
  const RobotModel truth(truth_params());
  const RobotModel nominal(default_robot_params());
  const CableOptions cables{true, false};
  const auto traj = excitation(truth, false);
  auto samples = synthesize_dynamics(truth, cables, *traj, 100.0);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::uniform_int_distribution<int> cable(0, 7);
  int corrupted = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    for (int i = 0; i < 8; ++i) samples[k].tensions_N[i] += noise(rng);
    if (k % 20 == 7) {  // 5 % of the samples: one tension off by 40 N
      samples[k].tensions_N[cable(rng)] += 40.0;
      ++corrupted;
    }
  }
  DynIdOptions o;
  o.cables = cables;
  o.tension_sigma_N = 0.5;
  const IdResult plain = identify_dynamics(nominal, samples, o);
  o.loss = RobustLoss::Huber;
  const IdResult huber = identify_dynamics(nominal, samples, o);
  o.loss = RobustLoss::Cauchy;
  const IdResult cauchy = identify_dynamics(nominal, samples, o);
  // Largest error in units of the robust fit's own sigma (the scale of what the clean data say).
  auto err = [&](const IdResult& r) {
    double e = 0.0;
    for (const auto& est : r.estimates)
      e = std::max(e, std::abs(est.value - truth_value(truth.params(), est.name)) /
                          cauchy.find(est.name)->sigma);
    return e;
  };
  EXPECT_LT(err(cauchy), 4.5);  // within the statistical scatter: the outliers are rejected
  EXPECT_LT(err(huber), 10.0);  // Huber still gives them a linear weight
  EXPECT_GT(err(plain), 5.0 * err(cauchy));
  EXPECT_GT(err(plain), 2.0 * err(huber));
  EXPECT_GE(cauchy.num_outliers, corrupted * 9 / 10);
}

TEST(Identification, DegenerateExcitationsAreNamed) {
  const RobotModel truth(truth_params());
  const CableOptions cables{true, false};
  DynIdOptions o;
  o.cables = cables;
  // A single pose held still: nothing but the static wrench is observed.
  {
    Pose hold;
    hold.p_world = Vec3(0.1, 0.2, -0.1);
    const auto traj = make_hold(hold, 1.0);
    const auto samples = synthesize_dynamics(truth, cables, *traj, 50.0);
    const IdResult r = identify_dynamics(RobotModel(default_robot_params()), samples, o);
    const auto& u = r.identifiability.unidentifiable;
    EXPECT_LT(r.identifiability.rank, r.identifiability.num_parameters);
    EXPECT_TRUE(std::isinf(r.identifiability.condition_number));
    for (const char* name : {"Ixx_kg_m2", "Iyy_kg_m2", "Izz_kg_m2", "Ixy_kg_m2", "Ixz_kg_m2",
                             "Iyz_kg_m2", "cable_density_kg_per_m", "com_z_m"}) {
      EXPECT_NE(std::find(u.begin(), u.end(), name), u.end()) << name;
      EXPECT_TRUE(std::isinf(r.find(name)->sigma)) << name;
    }
    // Mass and the horizontal centre of mass are seen by gravity alone.
    EXPECT_EQ(std::find(u.begin(), u.end(), "mass_kg"), u.end());
  }
  // A pure translation: no angular velocity or acceleration, so no inertia.
  {
    const auto traj = excitation(truth, true);
    const auto samples = synthesize_dynamics(truth, cables, *traj, 50.0);
    const IdResult r = identify_dynamics(RobotModel(default_robot_params()), samples, o);
    const auto& u = r.identifiability.unidentifiable;
    for (const char* name :
         {"Ixx_kg_m2", "Iyy_kg_m2", "Izz_kg_m2", "Ixy_kg_m2", "Ixz_kg_m2", "Iyz_kg_m2"})
      EXPECT_NE(std::find(u.begin(), u.end(), name), u.end()) << name;
    EXPECT_EQ(std::find(u.begin(), u.end(), "mass_kg"), u.end());
  }
}

TEST(Identification, ExcitationConditionNumber) {
  const RobotModel robot(default_robot_params());
  ExcitationOptions eo;
  eo.duration_s = 8.0;
  const Excitation ex = make_excitation(robot, eo);
  EXPECT_TRUE(std::isfinite(ex.condition_number));
  EXPECT_GT(ex.condition_number, 1.0);
  eo.translation_only = true;
  EXPECT_TRUE(std::isinf(make_excitation(robot, eo).condition_number));
  // Starts at rest at the centre.
  Reference ref;
  ex.trajectory->evaluate(0.0, ref);
  EXPECT_LT((ref.pose.p_world - eo.center_m).norm(), 1e-15);
  EXPECT_EQ(ref.twist.norm(), 0.0);
}

// Twist and acceleration of the excitation are the derivatives of its pose (central
// differences, second order).
TEST(Identification, ExcitationDerivativesAreConsistent) {
  const RobotModel robot(default_robot_params());
  const auto traj = excitation(robot, false);
  const double h = 1e-5;
  for (double t : {1.3, 2.7, 4.1, 6.9}) {
    Reference a, b, c;
    traj->evaluate(t - h, a);
    traj->evaluate(t, b);
    traj->evaluate(t + h, c);
    const Vec3 v = (c.pose.p_world - a.pose.p_world) / (2 * h);
    const Vec3 w = log_so3(c.pose.R_world_platform * a.pose.R_world_platform.transpose()) / (2 * h);
    EXPECT_LT((v - b.twist.head<3>()).norm(), 1e-7);
    EXPECT_LT((w - b.twist.tail<3>()).norm(), 1e-7);
    const Vec6 acc = (c.twist - a.twist) / (2 * h);
    EXPECT_LT((acc - b.accel).norm(), 1e-6);
  }
}

// ------------------------------------------------------------------------------------------
// Kinematic calibration

struct KinData {
  RobotParams truth;
  std::vector<KinSample> samples;
  VecM offsets;
};

KinData kin_data(int n, double noise_m, std::uint64_t seed, bool with_offsets,
                 bool perturb_platform = true) {
  KinData k;
  k.truth = default_robot_params();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  for (auto& a : k.truth.frame_anchors_m) a += 0.01 * Vec3(g(rng), g(rng), g(rng));
  if (perturb_platform)
    for (auto& b : k.truth.platform_anchors_m) b += 0.003 * Vec3(g(rng), g(rng), g(rng));
  const RobotModel truth(k.truth);
  k.offsets = VecM::Zero(truth.num_cables());
  if (with_offsets)
    for (int i = 0; i < k.offsets.size(); ++i) k.offsets[i] = 0.05 * g(rng);
  for (int s = 0; s < n; ++s) {
    KinSample ks;
    ks.pose = test::random_pose(rng, 0.4);
    ks.L_m = cable_lengths(truth, ks.pose) + k.offsets;
    for (int i = 0; i < ks.L_m.size(); ++i) ks.L_m[i] += noise_m * g(rng);
    k.samples.push_back(ks);
  }
  return k;
}

double anchor_error(const RobotParams& est, const RobotParams& truth) {
  double e = 0;
  for (std::size_t i = 0; i < truth.frame_anchors_m.size(); ++i)
    e = std::max(e, (est.frame_anchors_m[i] - truth.frame_anchors_m[i]).norm());
  return e;
}

TEST(Calibration, MeasuredPosesNoiseFreeRecoversAnchors) {
  const KinData k = kin_data(60, 0.0, 3, true);
  KinCalOptions o;
  o.fit_platform_anchors = true;
  o.fit_offsets = true;
  const IdResult r = calibrate_kinematics(RobotModel(default_robot_params()), k.samples, o);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.estimates.size(), 56u);
  EXPECT_TRUE(r.identifiability.unidentifiable.empty());
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_LT((r.params.frame_anchors_m[i] - k.truth.frame_anchors_m[i]).norm(),
              1e-6 * k.truth.frame_anchors_m[i].norm());
    EXPECT_LT((r.params.platform_anchors_m[i] - k.truth.platform_anchors_m[i]).norm(),
              1e-6 * k.truth.platform_anchors_m[i].norm());
    EXPECT_NEAR(r.find("offset" + std::to_string(i + 1) + "_m")->value,
                k.offsets[static_cast<int>(i)], 1e-6 * std::abs(k.offsets[static_cast<int>(i)]));
  }
}

TEST(Calibration, OffsetsOnlyRecoversZeroLengths) {
  KinData k = kin_data(40, 0.0, 5, true);
  // Anchors known (the truth is the nominal here), poses unknown.
  KinCalOptions o;
  o.mode = KinCalMode::OffsetsOnly;
  o.fit_frame_anchors = false;
  const IdResult r = calibrate_kinematics(RobotModel(k.truth), k.samples, o);
  ASSERT_TRUE(r.success) << r.message;
  ASSERT_EQ(r.estimates.size(), 8u);
  EXPECT_TRUE(r.identifiability.unidentifiable.empty());
  for (int i = 0; i < 8; ++i)
    EXPECT_NEAR(r.estimates[static_cast<std::size_t>(i)].value, k.offsets[i],
                1e-6 * std::abs(k.offsets[i]));
  // With the frame anchors free too, a rigid motion of the whole frame is a gauge: named.
  o.fit_frame_anchors = true;
  const IdResult g = calibrate_kinematics(RobotModel(k.truth), k.samples, o);
  EXPECT_LE(g.identifiability.rank, g.identifiability.num_parameters - 6);
  EXPECT_FALSE(g.identifiability.unidentifiable.empty());
}

TEST(Calibration, NoisyLengthsWithin3Sigma) {
  int inside = 0, total = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const KinData k = kin_data(50, 1e-4, 100 + seed, false, false);
    KinCalOptions o;
    o.length_sigma_m = 1e-4;
    const IdResult r = calibrate_kinematics(RobotModel(default_robot_params()), k.samples, o);
    ASSERT_TRUE(r.covariance_ok);
    for (std::size_t i = 0; i < 8; ++i)
      for (int c = 0; c < 3; ++c) {
        const Estimate& e = r.estimates[3 * i + static_cast<std::size_t>(c)];
        ++total;
        if (std::abs(e.value - k.truth.frame_anchors_m[i][c]) <= 3.0 * e.sigma) ++inside;
      }
  }
  EXPECT_GE(inside, static_cast<int>(std::ceil(0.99 * total))) << inside << " / " << total;
}

TEST(Calibration, RobustLossRejectsFivePercentOutliers) {
  KinData k = kin_data(80, 1e-4, 7, false, false);
  std::mt19937_64 rng(99);
  std::uniform_int_distribution<int> pick(0, 80 * 8 - 1);
  int corrupted = 0;
  std::vector<bool> bad(80 * 8, false);
  while (corrupted < 32) {  // 5 % of the 640 lengths, each off by 2 cm
    const int idx = pick(rng);
    if (bad[static_cast<std::size_t>(idx)]) continue;
    bad[static_cast<std::size_t>(idx)] = true;
    k.samples[static_cast<std::size_t>(idx / 8)].L_m[idx % 8] += 0.02;
    ++corrupted;
  }
  KinCalOptions o;
  o.length_sigma_m = 1e-4;
  const RobotModel nominal(default_robot_params());
  const IdResult plain = calibrate_kinematics(nominal, k.samples, o);
  o.loss = RobustLoss::Cauchy;
  const IdResult cauchy = calibrate_kinematics(nominal, k.samples, o);
  o.loss = RobustLoss::Huber;
  const IdResult huber = calibrate_kinematics(nominal, k.samples, o);
  const double e_plain = anchor_error(plain.params, k.truth);
  const double e_cauchy = anchor_error(cauchy.params, k.truth);
  const double e_huber = anchor_error(huber.params, k.truth);
  // Robust: within a few noise-level sigmas (the anchors' sigma is ~1e-4 m here).
  EXPECT_LT(e_cauchy, 1e-3);
  EXPECT_LT(e_huber, 2e-3);
  // Plain least squares is dragged by the outliers, measurably worse.
  EXPECT_GT(e_plain, 3.0 * e_cauchy);
  EXPECT_GT(e_plain, 1.5 * e_huber);
  EXPECT_GE(cauchy.num_outliers, corrupted);
}

TEST(Calibration, SinglePoseIsUnidentifiable) {
  const KinData k = kin_data(1, 0.0, 11, false);
  std::vector<KinSample> same(30, k.samples[0]);
  const IdResult r = calibrate_kinematics(RobotModel(default_robot_params()), same, {});
  EXPECT_LT(r.identifiability.rank, 24);
  EXPECT_EQ(r.identifiability.unidentifiable.size(), 24u);
}

// ------------------------------------------------------------------------------------------
// Logs

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("cdpr_test_identification_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

void write_dyn_log(const std::vector<DynSample>& samples, const std::string& path) {
  std::ofstream os(path);
  os.precision(17);
  os << "t_s,x_m,y_m,z_m,qw,qx,qy,qz";
  for (int i = 1; i <= 8; ++i) os << ",t" << i << "_N";
  os << "\n";
  for (const auto& s : samples) {
    const Quat q(s.pose.R_world_platform);
    os << s.t_s << ',' << s.pose.p_world.x() << ',' << s.pose.p_world.y() << ','
       << s.pose.p_world.z() << ',' << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z();
    for (int i = 0; i < 8; ++i) os << ',' << s.tensions_N[i];
    os << "\n";
  }
}

TEST(IdentificationLog, DifferentiatedLogRecoversTruth) {
  const RobotModel truth(truth_params());
  const CableOptions cables{true, false};
  const auto traj = excitation(truth, false);
  const auto samples = synthesize_dynamics(truth, cables, *traj, 1000.0);
  const std::string path = temp_path("dyn.csv");
  write_dyn_log(samples, path);
  // The synthetic tensions are W^+ F's, negative ones included (no plant applies those): keep
  // every sample here (the slack rule is tested in test_identification_honest.cpp).
  const IdentificationLog log = read_identification_log(path, 8, true, false, 2, nullptr, false);
  ASSERT_EQ(log.dynamics.size(), samples.size() - 4);
  // The local quadratic fit differentiates to O(h^2): close to the analytic values.
  EXPECT_LT((log.dynamics[500].accel - samples[502].accel).norm(), 1e-3);
  DynIdOptions o;
  o.cables = cables;
  const IdResult r = identify_dynamics(RobotModel(default_robot_params()), log.dynamics, o);
  EXPECT_NEAR(r.params.mass_kg, truth.mass_kg(), 1e-3 * truth.mass_kg());
  EXPECT_LT((r.params.inertia_kg_m2 - truth.inertia_kg_m2()).norm(), 1e-2 * 0.03);
}

TEST(IdentificationLog, BadLogsGiveClearErrors) {
  auto expect_error = [](const std::string& content, const std::string& fragment) {
    const std::string path = temp_path("bad.csv");
    std::ofstream(path) << content;
    try {
      read_identification_log(path, 8, true, false, 2);
      ADD_FAILURE() << "no error for: " << fragment;
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
    }
  };
  const std::string head = "t_s,x_m,y_m,z_m,qw,qx,qy,qz,t1_N,t2_N,t3_N,t4_N,t5_N,t6_N,t7_N,t8_N\n";
  std::string rows;
  for (int k = 0; k < 10; ++k)
    rows += std::to_string(0.001 * k) + ",0,0,-0.1,1,0,0,0,20,20,20,20,20,20,20,20\n";
  // Missing column.
  expect_error("t_s,x_m,y_m,z_m,qw,qx,qy,qz,t1_N,t2_N,t3_N,t4_N,t5_N,t6_N,t7_N\n",
               "missing column \"t8_N\"");
  // Non-finite value, named by row and column.
  expect_error(head + rows + "0.5,0,nan,-0.1,1,0,0,0,20,20,20,20,20,20,20,20\n",
               "row 12, column y_m: expected a finite number");
  // Too few samples.
  expect_error(head + "0,0,0,-0.1,1,0,0,0,20,20,20,20,20,20,20,20\n", "1 samples, expected");
  // Time not increasing.
  expect_error(head + rows + "0.001,0,0,-0.1,1,0,0,0,20,20,20,20,20,20,20,20\n",
               "row 12, column t_s");
  // Partial derivative group.
  expect_error("t_s,x_m,y_m,z_m,qw,qx,qy,qz,t1_N,t2_N,t3_N,t4_N,t5_N,t6_N,t7_N,t8_N,vx_m_s\n",
               "missing column \"vy_m_s\"");
  // Too few samples for the number of parameters (the fit itself).
  std::vector<DynSample> one(1);
  one[0].tensions_N = VecM::Constant(8, 20.0);
  EXPECT_THROW(identify_dynamics(RobotModel(default_robot_params()), one, {}), ConfigError);
}

TEST(IdentificationLog, SimulatorLogIsReadable) {
  // The simulator's own log format, with measured lengths for calibration.
  Scenario sc;
  sc.plant_robot = std::make_shared<const RobotModel>(default_robot_params());
  sc.controller_robot = sc.plant_robot;
  sc.controller.type = "integrated";
  HelixParams hp;
  hp.duration_s = 0.3;
  sc.trajectory = make_helix(hp);
  sc.sim.t_end_s = 0.3;
  const SimResult res = simulate(sc);
  const std::string path = temp_path("sim.csv");
  write_log_csv(res, 8, path);
  const IdentificationLog log = read_identification_log(path, 8, true, true, 2);
  EXPECT_EQ(log.kinematics.size(), res.log.size());
  // This short, fast helix makes the controller command negative tensions: the samples whose
  // +-2-row window holds a clipped row are excluded (and counted).
  EXPECT_TRUE(log.applied_tensions);
  int excluded = 0;
  for (std::size_t k = 2; k + 2 < res.log.size(); ++k) {
    bool slack = false;
    for (std::size_t j = k - 2; j <= k + 2; ++j)
      slack =
          slack || res.log[j].tension_clipped || !(res.log[j].applied_tensions_N.minCoeff() > 0);
    excluded += slack ? 1 : 0;
  }
  EXPECT_GT(excluded, 0);
  EXPECT_EQ(log.excluded_slack, excluded);
  EXPECT_EQ(log.dynamics.size(), res.log.size() - 4 - static_cast<std::size_t>(excluded));
  for (std::size_t k = 0; k < log.kinematics.size(); k += 50)
    EXPECT_LT((log.kinematics[k].L_m - cable_lengths(*sc.plant_robot, log.kinematics[k].pose))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-6);
}

// ------------------------------------------------------------------------------------------
// The identified controller model

TEST(IdentifiedModel, ScenarioSubstitutesEstimates) {
  IdResult r;
  r.success = true;  // a scenario refuses unsuccessful estimates (test_identification_honest)
  r.params = truth_params();
  const std::string est = temp_path("estimates.json");
  { std::ofstream(est) << result_to_json(r, "dynamics").dump(2); }
  const nlohmann::json j = {{"robot", robot_to_json(RobotModel(default_robot_params()))},
                            {"controller", {{"model", {{"identified", "estimates.json"}}}}}};
  const Scenario sc = scenario_from_json(j, "test", std::filesystem::path(est).parent_path());
  EXPECT_EQ(sc.controller_robot->mass_kg(), 5.3);
  EXPECT_EQ(sc.controller_robot->inertia_kg_m2(), truth_params().inertia_kg_m2);
  EXPECT_EQ(sc.controller_robot->com_platform_m(), truth_params().com_platform_m);
  EXPECT_EQ(sc.plant_robot->mass_kg(), 5.0);
  // A missing file is a clear error naming it.
  const nlohmann::json bad = {{"robot", robot_to_json(RobotModel(default_robot_params()))},
                              {"controller", {{"model", {{"identified", "nope.json"}}}}}};
  try {
    scenario_from_json(bad, "test", std::filesystem::path(est).parent_path());
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.json"), std::string::npos);
  }
}

// The scenario reader takes the step through its hook (scenario_json.hpp), not through the
// identification code: a replaced reader is what it calls, and an empty one restores the
// built-in.
TEST(IdentifiedModel, ScenarioCallsTheReaderHook) {
  std::string seen;
  set_identified_params_reader([&seen](const RobotParams& base, const std::string& path) {
    seen = path;
    RobotParams p = base;
    p.mass_kg = 6.5;
    return p;
  });
  const nlohmann::json j = {{"robot", robot_to_json(RobotModel(default_robot_params()))},
                            {"controller", {{"model", {{"identified", "any.json"}}}}}};
  const Scenario sc = scenario_from_json(j, "test", "/nowhere");
  set_identified_params_reader(nullptr);
  EXPECT_EQ(seen, "/nowhere/any.json");
  EXPECT_EQ(sc.controller_robot->mass_kg(), 6.5);
  EXPECT_EQ(sc.plant_robot->mass_kg(), 5.0);
  try {  // the built-in reader again: the file does not exist
    scenario_from_json(j, "test", "/nowhere");
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nowhere/any.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace cdpr
