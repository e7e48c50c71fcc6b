// Simulator and plant features against their definitions:
//   encoder quantisation (sampled control, encoder_resolution_m = q): the controller sees
//     lengths that are integer multiples of q, within q / 2 of the true ones;
//   slack cables: a negative command acts as 0, so a run whose command has a negative entry is
//     identical to the run with that entry zeroed (and differs without slack_cables);
//   coriolis_feedforward adds exactly the rigid body's gyroscopic term w x I w (the plant's H
//     at the reference state) to the IDC wrench;
//   cable weight ("weight_only"): G gains, per cable, the axial weight and half the transverse
//     weight rho L ((g.s) s + (g - (g.s) s) / 2) at B_i, and nothing else changes;
//   internal force (docs/MODEL.md §Metrics): a push c n along a unit null-space vector of the
//     true W is reported at its full size c and changes no motion; a push in range(W^T) is
//     reported as 0; with the exact model and no joint-loop error the metric vanishes; with an
//     exact model the joint term's null-space part is second order in the pose error.
// Slack, recording and pushes use controllers registered by this test (a program may add
// entries).
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <vector>

#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/dynamics.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/simulation.hpp"
#include "test_util.hpp"

namespace cdpr {
namespace {

// What the recording controller saw: measured pose and lengths, one entry per compute().
struct Seen {
  Pose pose;
  VecM L;
};
std::vector<Seen>& seen() {
  static std::vector<Seen> s;
  return s;
}

// The IDC law; "test_recorder" also keeps the measurement, "test_slack" then overrides the
// command of cable 0 with its option cable0_N.
class TestController final : public Controller {
 public:
  TestController(const RobotModel& m, const ControllerConfig& c, bool record)
      : Controller(m, c), record_(record) {
    if (!record) cable0_ = c.options.number("cable0_N");
  }
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    if (record_) seen().push_back({y.pose, y.L});
    begin_step(y, ref, true);
    Vec6 F = gravity_wrench(y, ref, true);
    add_workspace_pd(y, ref, F);
    add_idc_feedforward(y, ref, F);
    distribute(F);
    if (!record_) out_.tensions_N[0] = cable0_;
    return finish();
  }

 private:
  bool record_;
  double cable0_ = 0.0;
};

// IDC plus a fixed push: null_N along the null-space vector of W (at the measured pose, from an
// SVD, independent of the simulator's projector) or range_N along W^T (1, ..., 1) / |.|.
class PushController final : public Controller {
 public:
  PushController(const RobotModel& m, const ControllerConfig& c)
      : Controller(m, c),
        null_N_(c.options.number("null_N")),
        range_N_(c.options.number("range_N")) {}
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    begin_step(y, ref, true);
    Vec6 F = gravity_wrench(y, ref, true);
    add_workspace_pd(y, ref, F);
    add_idc_feedforward(y, ref, F);
    distribute(F);
    const Eigen::MatrixXd W = W_;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(W, Eigen::ComputeFullV);
    const Eigen::VectorXd n = svd.matrixV().col(W.cols() - 1);  // |n| = 1, W n = 0
    const Eigen::VectorXd r = W.transpose() * Vec6::Ones();
    out_.tensions_N += null_N_ * n + range_N_ * r / r.norm();
    return finish();
  }

 private:
  double null_N_, range_N_;
};

void register_test_controllers() {
  static const bool done = [] {
    ControllerEntry push;
    push.name = "test_push";
    push.description = "IDC plus a push along null(W) and along range(W^T)";
    push.options = {{"null_N", OptionValue::of_number(0.0), "size of the null-space push"},
                    {"range_N", OptionValue::of_number(0.0), "size of the range-space push"}};
    push.make = [](const RobotModel& m, const ControllerConfig& c) {
      return std::unique_ptr<Controller>(new PushController(m, c));
    };
    controller_registry().add(push);
    ControllerEntry rec;
    rec.name = "test_recorder";
    rec.description = "IDC, recording its measurements";
    rec.make = [](const RobotModel& m, const ControllerConfig& c) {
      return std::unique_ptr<Controller>(new TestController(m, c, true));
    };
    controller_registry().add(rec);
    ControllerEntry sl;
    sl.name = "test_slack";
    sl.description = "IDC with cable 0 commanded to cable0_N";
    sl.options = {{"cable0_N", OptionValue::of_number(0.0), "command of cable 0"}};
    sl.make = [](const RobotModel& m, const ControllerConfig& c) {
      return std::unique_ptr<Controller>(new TestController(m, c, false));
    };
    controller_registry().add(sl);
    return true;
  }();
  (void)done;
}

Scenario hold_scenario(const std::string& type, double t_end) {
  register_test_controllers();
  Scenario sc;
  sc.plant_robot = std::make_shared<const RobotModel>(default_robot_params());
  sc.controller_robot = sc.plant_robot;
  sc.controller.type = type;
  sc.plant.cables = CableOptions{};
  Pose home;
  home.p_world = Vec3(0.05, -0.1, -0.1);
  sc.trajectory = make_hold(home, t_end);
  sc.sim.offset_position_m = Vec3(0.003, 0.002, -0.001);
  sc.sim.offset_rotation_rad = Vec3(0.0, 0.01, 0.0);
  sc.sim.t_end_s = t_end;
  sc.sim.log_rate_hz = 200;
  return sc;
}

TEST(SimFeatures, EncoderLengthsAreMultiplesOfTheResolution) {
  const double q = 1e-4;
  Scenario sc = hold_scenario("test_recorder", 0.3);
  sc.sim.sampled = true;
  sc.sim.rate_hz = 1000;
  sc.sim.encoder_resolution_m = q;
  // Rotational gains that a 1 kHz sample-and-hold loop keeps stable (the defaults give
  // K_vw T / I = 1e3 * 1e-3 / 0.033 = 30, far beyond the discrete-time limit of about 2).
  sc.controller.Kpw << 1e4, 1e4, 1e4, 100, 100, 100;
  sc.controller.Kvw << 1e3, 1e3, 1e3, 10, 10, 10;
  seen().clear();
  const SimResult r = simulate(sc);
  ASSERT_EQ(r.status, RunStatus::Ok) << r.report();
  ASSERT_GE(seen().size(), 250u);  // one sample per ms
  const RobotModel& robot = *sc.plant_robot;
  int moved = 0;
  for (const Seen& s : seen()) {
    // Without pose noise the measured pose is the true one: the true lengths follow from it.
    const VecM L_true = cable_lengths(robot, s.pose);
    for (int i = 0; i < robot.num_cables(); ++i) {
      const double k = s.L[i] / q;
      EXPECT_NEAR(k, std::round(k), 1e-6) << "cable " << i;
      EXPECT_LE(std::abs(s.L[i] - L_true[i]), 0.5 * q * (1.0 + 1e-9)) << "cable " << i;
      if (std::abs(s.L[i] - L_true[i]) > 1e-3 * q) ++moved;
    }
  }
  // The quantiser does act: almost no true length is a multiple of q by chance.
  EXPECT_GT(moved, static_cast<int>(seen().size()));

  // Without a resolution the controller sees the true lengths.
  sc.sim.encoder_resolution_m = 0.0;
  seen().clear();
  ASSERT_EQ(simulate(sc).status, RunStatus::Ok);
  for (const Seen& s : seen())
    EXPECT_LT((s.L - cable_lengths(robot, s.pose)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SimFeatures, SlackCablesTreatANegativeCommandAsZero) {
  auto run = [](double cable0, bool slack) {
    Scenario sc = hold_scenario("test_slack", 0.2);
    sc.controller.options.set("cable0_N", OptionValue::of_number(cable0));
    sc.plant.slack_cables = slack;
    return simulate(sc);
  };
  const SimResult neg = run(-50.0, true), zero = run(0.0, true), pushing = run(-50.0, false);
  ASSERT_EQ(neg.log.size(), zero.log.size());
  ASSERT_GT(neg.log.size(), 10u);
  EXPECT_EQ(neg.status, zero.status);
  for (std::size_t k = 0; k < neg.log.size(); ++k) {
    EXPECT_EQ(neg.log[k].actual.p_world, zero.log[k].actual.p_world) << k;
    EXPECT_EQ(neg.log[k].actual.R_world_platform, zero.log[k].actual.R_world_platform) << k;
  }
  // A cable that may push moves the platform differently: the test above is not vacuous.
  double diff = 0.0;
  for (std::size_t k = 0; k < std::min(neg.log.size(), pushing.log.size()); ++k)
    diff = std::max(diff, (neg.log[k].actual.p_world - pushing.log[k].actual.p_world).norm());
  EXPECT_GT(diff, 1e-6);
}

TEST(SimFeatures, InternalForceOfANullSpacePushIsItsSize) {
  auto run = [](double null_N, double range_N) {
    Scenario sc = hold_scenario("test_push", 0.2);
    sc.controller.options.set("null_N", OptionValue::of_number(null_N));
    sc.controller.options.set("range_N", OptionValue::of_number(range_N));
    sc.plant.slack_cables = false;  // a push may take a tension below 0: keep it linear
    return simulate(sc);
  };
  const SimResult plain = run(0.0, 0.0), pushed = run(25.0, 0.0), ranged = run(0.0, 5.0);
  ASSERT_EQ(pushed.status, RunStatus::Ok) << pushed.report();
  EXPECT_EQ(plain.metrics.max_internal_force_N, 0.0);  // t_cmd = t_TD: nothing beyond TD
  EXPECT_NEAR(pushed.metrics.max_internal_force_N, 25.0, 1e-9);
  EXPECT_NEAR(pushed.metrics.rms_internal_force_N, 25.0, 1e-9);
  // An internal force moves nothing (W n = 0): the same motion to rounding.
  ASSERT_EQ(plain.log.size(), pushed.log.size());
  for (std::size_t k = 0; k < plain.log.size(); ++k)
    EXPECT_LT((plain.log[k].actual.p_world - pushed.log[k].actual.p_world).norm(), 1e-12) << k;
  // A push in range(W^T) is a wrench, not an internal force.
  ASSERT_EQ(ranged.status, RunStatus::Ok) << ranged.report();
  EXPECT_LT(ranged.metrics.max_internal_force_N, 1e-9);
}

TEST(SimFeatures, InternalForceVanishesWithTheExactModelAndNoJointError) {
  // Started on the hold pose at rest with the exact model: t_j = K_pj (L - L_d) + ... = 0 up to
  // rounding, for every controller.
  for (const std::string type : {"joint", "workspace", "idc", "integrated"}) {
    Scenario sc = hold_scenario(type, 0.2);
    sc.sim.offset_position_m.setZero();
    sc.sim.offset_rotation_rad.setZero();
    const SimResult r = simulate(sc);
    ASSERT_EQ(r.status, RunStatus::Ok) << type;
    EXPECT_LT(r.metrics.max_internal_force_N, 1e-6) << type;
    if (type == "workspace" || type == "idc") {
      EXPECT_EQ(r.metrics.max_internal_force_N, 0.0);
    }
  }
}

TEST(SimFeatures, InternalForceOfTheExactModelIsSecondOrderInThePoseError) {
  // On a hold (xdot_d = 0) N^T t_j = K_pj N^T (L(x) - L(x_d)) + K_vj N^T J(x) xdot, and
  // N^T J(x) = 0: only the second-order part of L(x) - L(x_d) remains. Doubling the initial
  // offset doubles the motion to first order, so the metric grows 4x.
  auto run = [](double scale) {
    Scenario sc = hold_scenario("integrated", 0.2);
    sc.sim.offset_position_m *= scale;
    sc.sim.offset_rotation_rad *= scale;
    return simulate(sc);
  };
  const SimResult a = run(0.25), b = run(0.5);
  ASSERT_EQ(a.status, RunStatus::Ok);
  ASSERT_GT(a.metrics.max_internal_force_N, 1e-6);
  EXPECT_NEAR(b.metrics.max_internal_force_N / a.metrics.max_internal_force_N, 4.0, 0.1);
}

TEST(SimFeatures, CoriolisFeedforwardIsTheGyroscopicTerm) {
  RobotParams p = default_robot_params();
  p.inertia_kg_m2 = Vec3(0.03, 0.05, 0.07).asDiagonal();  // anisotropic
  const RobotModel robot(p);
  std::mt19937_64 rng(3);
  for (const std::string type : {"idc", "integrated"}) {
    ControllerConfig on, off;
    on.type = off.type = type;
    on.coriolis_feedforward = true;
    const auto c_on = make_controller(robot, on), c_off = make_controller(robot, off);
    for (int n = 0; n < 5; ++n) {
      Reference ref;
      ref.pose = test::random_pose(rng, 0.3);
      ref.twist << 0.0, 0.0, 0.0, 1.5, -0.7, 2.0;  // a pure rotation, constant w
      Measurement y;
      y.pose = ref.pose;
      y.twist = ref.twist;
      KinematicsData kd(robot);
      inverse_kinematics(robot, y.pose, kd);
      y.L = kd.L;
      y.Ldot = kd.J * y.twist;
      const Vec6 F_on = c_on->compute(y, ref).wrench_request;
      const Vec6 F_off = c_off->compute(y, ref).wrench_request;
      // The plant's own H at this state (platform only, centre of mass at G).
      DynamicsData d(robot);
      compute_dynamics(robot, CableOptions{}, ref.pose, ref.twist, d);
      EXPECT_LT((F_on - F_off - d.H).norm(), 1e-12 * (1.0 + d.H.norm())) << type;
      EXPECT_GT(d.H.tail<3>().norm(), 0.01) << "anisotropic inertia: w x I w != 0";
      const Vec3 w = ref.twist.tail<3>();
      const Mat3 R = ref.pose.R_world_platform;
      EXPECT_LT(
          ((F_on - F_off).tail<3>() - w.cross(R * p.inertia_kg_m2 * R.transpose() * w)).norm(),
          1e-12);
      EXPECT_EQ((F_on - F_off).head<3>(), Vec3::Zero());
    }
  }
}

TEST(SimFeatures, CableWeightAddsTheDocumentedShareToG) {
  RobotParams p = default_robot_params();
  p.cable_density_kg_per_m = 0.5;  // heavy cables so the term is well above rounding
  const RobotModel robot(p);
  CableOptions weight_only, massless, both;
  ASSERT_TRUE(parse_cable_model("weight_only", weight_only));
  ASSERT_TRUE(parse_cable_model("massless", massless));
  ASSERT_TRUE(parse_cable_model("inertial_with_weight", both));
  EXPECT_TRUE(weight_only.weight && !weight_only.inertia);
  std::mt19937_64 rng(5);
  const Vec3 g = robot.gravity_m_s2();
  for (int n = 0; n < 10; ++n) {
    const Pose x = test::random_pose(rng);
    const Vec6 twist = test::random_vec6(rng, 0.5);
    DynamicsData dw(robot), d0(robot), db(robot), di(robot);
    compute_dynamics(robot, weight_only, x, twist, dw);
    compute_dynamics(robot, massless, x, twist, d0);
    compute_dynamics(robot, both, x, twist, db);
    compute_dynamics(robot, CableOptions{true, false}, x, twist, di);
    Vec6 expect = d0.G;
    for (int i = 0; i < robot.num_cables(); ++i) {
      const Vec3 s = dw.kin.s.col(i), E = dw.kin.E.col(i);
      const double mass = p.cable_density_kg_per_m * dw.kin.L[i];
      const Vec3 axial = g.dot(s) * s;
      const Vec3 f = mass * (axial + 0.5 * (g - axial));  // the weight reaching B_i
      // G is what the cables must hold: the cable weight pulls on the platform, so G gains -f.
      expect.head<3>() -= f;
      expect.tail<3>() -= E.cross(f);
      // The same force from the per-cable model, at zero tension and at rest.
      const Vec3 fc = cable_force_on_platform(weight_only, p.cable_density_kg_per_m, dw.kin.L[i], s,
                                              Vec3::Zero(), Vec3::Zero(), g, 0.0);
      EXPECT_LT((fc - f).norm(), 1e-12);
    }
    EXPECT_LT((dw.G - expect).norm(), 1e-12);
    // Weight touches only G; inertia and weight add independently.
    EXPECT_EQ(dw.M, d0.M);
    EXPECT_EQ(dw.H, d0.H);
    EXPECT_LT((db.G - dw.G).norm(), 1e-12);
    EXPECT_LT((db.M - di.M).norm(), 1e-12);
    EXPECT_LT((db.H - di.H).norm(), 1e-12);
  }
  // A vertical cable hangs with its whole weight on B: f = rho L g.
  const Vec3 down(0, 0, -1);
  const Vec3 fv =
      cable_force_on_platform(weight_only, 0.5, 2.0, down, Vec3::Zero(), Vec3::Zero(), g, 0.0);
  EXPECT_LT((fv - 0.5 * 2.0 * g).norm(), 1e-12);
  // A horizontal one: half of it (the eyelet at A carries the other half).
  const Vec3 fh = cable_force_on_platform(weight_only, 0.5, 2.0, Vec3::UnitX(), Vec3::Zero(),
                                          Vec3::Zero(), g, 0.0);
  EXPECT_LT((fh - 0.5 * 0.5 * 2.0 * g).norm(), 1e-12);
}

}  // namespace
}  // namespace cdpr
