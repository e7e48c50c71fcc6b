// Every registered entry of every family, built with its defaults and run:
//   controllers: regulation to a hold pose converges; at the reference (e = 0, t_j = 0) the
//     command satisfies W t = F with F = G^ (no acceleration is asked for);
//   tension methods: W t = F within the bounds on a case feasible for all of them, and a claim
//     of optimality is the minimum norm;
//   trajectories: twist and acceleration are the time derivatives of pose and twist
//     (central finite differences);
//   disturbances: finite and a pure function of time.
// And the registry mechanics: duplicates throw, unknown names list the choices, the help text
// names every entry; the controllers' common options are their table (controller_options()).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>

#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/disturbance.hpp"
#include "cdpr/io/controller_json.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "cdpr/trajectory/trajectory.hpp"
#include "test_util.hpp"

namespace cdpr {
namespace {

constexpr double kDeg = M_PI / 180.0;

// ---------------------------------------------------------------------------------------------
// Controllers

Scenario regulation(const std::string& type) {
  Scenario sc;
  sc.plant_robot = std::make_shared<const RobotModel>(default_robot_params());
  sc.controller_robot = sc.plant_robot;
  sc.controller.type = type;
  sc.plant.cables = CableOptions{};  // massless: the controller's model is exact
  Pose home;
  home.p_world = Vec3(0.0, 0.0, -0.1);
  sc.trajectory = make_hold(home, 2.0);
  sc.sim.offset_position_m = Vec3(0.01, 0.0, 0.0);
  sc.sim.offset_rotation_rad = Vec3(0.0, 0.0, 1.0 * kDeg);
  sc.sim.t_end_s = 2.0;
  sc.sim.log_rate_hz = 50;
  return sc;
}

TEST(Registries, EveryControllerRegulatesWithItsDefaults) {
  const auto names = controller_registry().names();
  ASSERT_FALSE(names.empty());
  for (const std::string& name : names) {
    const SimResult r = simulate(regulation(name));
    ASSERT_EQ(r.status, RunStatus::Ok) << name;
    ASSERT_FALSE(r.log.empty()) << name;
    const Vec6 e_end = r.log.back().error;
    EXPECT_LT(e_end.head<3>().norm(), 1e-5) << name;         // from 1 cm
    EXPECT_LT(e_end.tail<3>().norm(), 1e-3 * kDeg) << name;  // from 1 deg
  }
}

TEST(Registries, EveryControllerSatisfiesTheWrenchAtTheReference) {
  // Measured = desired (pose, twist, lengths, rates): e = 0 and t_j = 0, and a hold asks for no
  // acceleration, so every law requests F = G^ and its command must give W t = F.
  const RobotModel robot(default_robot_params());
  std::mt19937_64 rng(7);
  for (const std::string& name : controller_registry().names()) {
    ControllerConfig cfg;
    cfg.type = name;
    const auto ctrl = make_controller(robot, cfg);
    for (int k = 0; k < 5; ++k) {
      Reference ref;
      ref.pose = test::random_pose(rng, 0.1);
      KinematicsData kd(robot);
      inverse_kinematics(robot, ref.pose, kd);
      Measurement y;
      y.pose = ref.pose;
      y.L = kd.L;
      y.Ldot = VecM::Zero(robot.num_cables());
      const ControlOutput& out = ctrl->compute(y, ref);
      const Vec6 G = robot.gravity_wrench(ref.pose.R_world_platform);
      EXPECT_LT((out.wrench_request - G).norm(), 1e-9) << name;
      ASSERT_TRUE(td_success(out.td.status)) << name << ": " << to_string(out.td.status);
      const Mat6M W = structure_matrix(kd);
      EXPECT_LT((W * out.tensions_N - out.wrench_request).norm(), 1e-8) << name;
      EXPECT_GE((out.tensions_N - robot.t_min_N()).minCoeff(), -1e-8) << name;
      EXPECT_LE((out.tensions_N - robot.t_max_N()).maxCoeff(), 1e-8) << name;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Tension methods

TEST(Registries, EveryTensionMethodSolvesAFeasibleCase) {
  // F = W t_m with t_m = (t_min + t_max) / 2 on every cable: feasible (t_m itself), and the
  // closed forms return t_m + W^+ (F - W t_m) = t_m exactly. Every method must succeed with
  // W t = F within the bounds, and the minimum-norm methods (status Optimal) agree and are
  // no larger than any other solution. The one exception is the pseudo-inverse: W^+ F = W^T y
  // has t_i = w_i . y, and at a pose with wrench closure (the cables' wrenches w_i positively
  // span R^6) no y makes every w_i . y positive, so W^+ F always has a negative tension. For it
  // the test checks what it promises instead: W t = F, t orthogonal to null(W), Infeasible.
  const RobotModel robot(default_robot_params());
  const double tmin = robot.params().t_min_N, tmax = robot.params().t_max_N;  // on every cable
  const int m = robot.num_cables();
  const VecM tm = VecM::Constant(m, 0.5 * (tmin + tmax));
  KinematicsData kd(robot);
  std::mt19937_64 rng(11);
  for (int k = 0; k < 20; ++k) {
    inverse_kinematics(robot, test::random_pose(rng), kd);
    const Mat6M W = structure_matrix(kd);
    const Vec6 F = W * tm;
    const Eigen::MatrixXd Wd = W;
    const Eigen::MatrixXd Nul = Wd.fullPivLu().kernel();  // m x (m - 6)
    ASSERT_EQ(Nul.cols(), m - 6);
    double best = INFINITY;
    std::vector<std::pair<std::string, VecM>> optimal;
    std::vector<double> norms;
    for (const TensionMethodEntry* e : tension_method_registry().entries()) {
      ASSERT_NE(e->solve, nullptr) << e->name;
      VecM t;
      const TdResult r = e->solve(W, F, test::bounds(W, tmin, tmax), t);
      ASSERT_EQ(t.size(), m) << e->name;
      EXPECT_NEAR(r.residual_N, (W * t - F).norm(), 1e-8) << e->name;
      if (e->name == "pseudo_inverse") {
        EXPECT_LT((W * t - F).norm(), 1e-8);
        EXPECT_LT((Nul.transpose() * Eigen::VectorXd(t)).norm(), 1e-8);
        EXPECT_LT(t.minCoeff(), 0.0);
        EXPECT_EQ(r.status, TdStatus::Infeasible);
        continue;
      }
      ASSERT_TRUE(td_success(r.status)) << e->name << ": " << to_string(r.status);
      EXPECT_LT((W * t - F).norm(), 1e-8) << e->name;
      EXPECT_GE(t.minCoeff(), tmin - 1e-8) << e->name;
      EXPECT_LE(t.maxCoeff(), tmax + 1e-8) << e->name;
      EXPECT_LT(r.bound_violation_N, 1e-8) << e->name;
      if (e->name == "closed_form" || e->name == "improved_closed_form" ||
          e->name == "mid_range") {  // mid_range: t_m is its (unconstrained) optimum
        EXPECT_LT((t - tm).cwiseAbs().maxCoeff(), 1e-9) << e->name;
      }
      norms.push_back(t.norm());
      // Optimal for another objective than |t|_2 (docs/MODEL.md §Tension distribution).
      const bool other_objective =
          e->name == "max_margin" || e->name == "min_inf_norm" || e->name == "mid_range";
      if (r.status == TdStatus::Optimal && !other_objective) {
        optimal.emplace_back(e->name, t);
        best = std::min(best, t.norm());
      }
    }
    ASSERT_FALSE(optimal.empty());
    for (const auto& [name, t] : optimal)
      EXPECT_LT((t - optimal.front().second).cwiseAbs().maxCoeff(), 1e-5)
          << name << " vs " << optimal.front().first;
    for (const double n : norms) EXPECT_GE(n, best - 1e-6);
  }
}

// ---------------------------------------------------------------------------------------------
// Trajectories

std::string write_csv(const std::string& dir) {
  // A smooth motion sampled at 20 Hz over 2 s: positions and a rotation about a fixed axis.
  const std::string path = dir + "/traj.csv";
  std::ofstream f(path);
  f << "t,x,y,z,qw,qx,qy,qz\n";
  const Vec3 axis = Vec3(1.0, -2.0, 0.5).normalized();
  for (int i = 0; i <= 40; ++i) {
    const double t = 0.05 * i;
    const double a = 0.1 * std::sin(1.3 * t);
    f.precision(17);
    f << t << "," << 0.05 * std::sin(2.0 * t) << "," << 0.04 * std::cos(1.5 * t) << ","
      << -0.1 + 0.02 * t * t << "," << std::cos(a / 2) << "," << std::sin(a / 2) * axis.x() << ","
      << std::sin(a / 2) * axis.y() << "," << std::sin(a / 2) * axis.z() << "\n";
  }
  return path;
}

TEST(Registries, EveryTrajectoryHasConsistentDerivatives) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("cdpr_test_registries_" + std::to_string(::getpid())))
                              .string();
  std::filesystem::create_directories(dir);
  // Values for the required options of the built-ins; a new entry with a required option that
  // is not listed here fails the test, so that it gets covered.
  const std::map<std::string, OptionValue> required = {
      {"p_m", OptionValue::of_vec3(Vec3(0.05, -0.1, -0.05))},
      {"p0_m", OptionValue::of_vec3(Vec3(0.0, 0.0, -0.1))},
      {"p1_m", OptionValue::of_vec3(Vec3(0.1, 0.2, 0.05))},
      {"duration_s", OptionValue::of_number(2.0)},
      {"path", OptionValue::of_text(write_csv(dir), OptionKind::Path)},
  };
  const TrajectoryRegistry& reg = trajectory_registry();
  for (const TrajectoryEntry* e : reg.entries()) {
    OptionValues o(reg.schema_of(*e));
    for (const OptionSpec& s : reg.schema_of(*e))
      if (s.required) {
        const auto it = required.find(s.name);
        ASSERT_NE(it, required.end()) << e->name << ": no test value for " << s.name;
        o.set(s.name, it->second);
      }
    // A rotation for point_to_point, so that its angular terms are exercised too.
    if (e->name == "point_to_point") o.set("q1_wxyz", OptionValue::of_quat(0.96, 0.1, 0.2, 0.15));
    const std::unique_ptr<Trajectory> traj = e->make(o);
    ASSERT_NE(traj, nullptr) << e->name;
    const double T = traj->duration_s() > 0 ? traj->duration_s() : 1.0;
    constexpr double h = 1e-5;
    for (const double u : {0.13, 0.37, 0.5, 0.71, 0.93}) {
      const double t = u * T;
      Reference r0, rm, rp;
      traj->evaluate(t, r0);
      traj->evaluate(t - h, rm);
      traj->evaluate(t + h, rp);
      EXPECT_LT(orthonormality_error(r0.pose.R_world_platform), 1e-12) << e->name;
      Vec6 fd;
      fd.head<3>() = (rp.pose.p_world - rm.pose.p_world) / (2 * h);
      fd.tail<3>() =
          log_so3(rp.pose.R_world_platform * rm.pose.R_world_platform.transpose()) / (2 * h);
      const Vec6 fda = (rp.twist - rm.twist) / (2 * h);
      EXPECT_LT((fd - r0.twist).norm(), 1e-6 * (1.0 + r0.twist.norm())) << e->name << " t=" << t;
      EXPECT_LT((fda - r0.accel).norm(), 1e-5 * (1.0 + r0.accel.norm())) << e->name << " t=" << t;
      EXPECT_TRUE(r0.twist.allFinite() && r0.accel.allFinite()) << e->name;
    }
  }
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Disturbances

TEST(Registries, EveryDisturbanceEvaluates) {
  for (const std::string& name : disturbance_registry().names()) {
    DisturbanceSpec spec;
    spec.type = name;
    const auto d = make_disturbance(spec);
    ASSERT_NE(d, nullptr) << name;
    for (const double t : {0.0, 0.25, 1.0, 3.7}) {
      const Vec6 w = d->at(t);
      EXPECT_TRUE(w.allFinite()) << name;
      EXPECT_EQ(w, d->at(t)) << name << ": not a pure function of time";
    }
    // With amplitude 1 on every DOF (if the entry has an amplitude) still finite and bounded by
    // the amplitude times sqrt(2 K) for the random profile, the worst built-in (K = 16).
    if (disturbance_registry().at(name).options.size() > 0) {
      spec.options.set("amplitude", OptionValue::of_vec6(Vec6::Ones()));
      const auto d1 = make_disturbance(spec);
      for (const double t : {0.0, 0.25, 1.0, 3.7})
        EXPECT_LE(d1->at(t).cwiseAbs().maxCoeff(), std::sqrt(32.0) + 1e-12) << name;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Registry mechanics

template <class Reg>
void check_unknown_and_help(const Reg& reg) {
  try {
    reg.at("no_such_entry");
    ADD_FAILURE() << reg.family() << ": unknown name accepted";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("no_such_entry"), std::string::npos) << msg;
    for (const std::string& n : reg.names())
      EXPECT_NE(msg.find("\"" + n + "\""), std::string::npos) << reg.family() << ": " << msg;
  }
  const std::string help = registry_help(reg);
  for (const std::string& n : reg.names())
    EXPECT_NE(help.find("  " + n + " "), std::string::npos) << reg.family() << ": " << n;
}

TEST(Registries, UnknownNamesListTheChoicesAndHelpNamesEveryEntry) {
  check_unknown_and_help(controller_registry());
  check_unknown_and_help(tension_method_registry());
  check_unknown_and_help(trajectory_registry());
  check_unknown_and_help(disturbance_registry());
}

TEST(Registries, FactoriesRejectUnknownNames) {
  const RobotModel robot(default_robot_params());
  ControllerConfig cfg;
  cfg.type = "no_such_controller";
  EXPECT_THROW(make_controller(robot, cfg), ConfigError);
  cfg.type = "idc";
  cfg.tension_distribution = "no_such_method";
  EXPECT_THROW(make_controller(robot, cfg), ConfigError);
  DisturbanceSpec spec;
  spec.type = "no_such_disturbance";
  EXPECT_THROW(make_disturbance(spec), ConfigError);
}

TEST(Registries, DuplicateRegistrationThrows) {
  // Into the live registries: the built-in names are taken, and add() throws before it changes
  // anything.
  const std::size_t n = tension_method_registry().names().size();
  TensionMethodEntry dup;
  dup.name = "exact";
  EXPECT_THROW(tension_method_registry().add(dup), ConfigError);
  EXPECT_EQ(tension_method_registry().names().size(), n);
  ControllerEntry c;
  c.name = controller_registry().names().front();
  EXPECT_THROW(controller_registry().add(c), ConfigError);
  TrajectoryEntry t;
  t.name = "helix";
  EXPECT_THROW(trajectory_registry().add(t), ConfigError);
  DisturbanceEntry d;
  d.name = "none";
  EXPECT_THROW(disturbance_registry().add(d), ConfigError);

  // A fresh registry: the first add works, the second of the same name throws, an empty name
  // and an option shadowing a common one throw.
  Registry<DisturbanceEntry> r("thing", {{"seed", OptionValue::of_integer(1), "s"}});
  DisturbanceEntry a;
  a.name = "a";
  r.add(a);
  EXPECT_THROW(r.add(a), ConfigError);
  DisturbanceEntry empty;
  EXPECT_THROW(r.add(empty), ConfigError);
  DisturbanceEntry shadow;
  shadow.name = "b";
  shadow.options = {{"seed", OptionValue::of_integer(2), "again"}};
  EXPECT_THROW(r.add(shadow), ConfigError);
  EXPECT_EQ(r.names(), std::vector<std::string>{"a"});
}

TEST(Registries, ListingOrderIsRankThenName) {
  Registry<DisturbanceEntry> r("thing");
  for (const auto& [name, rank] : std::vector<std::pair<std::string, int>>{
           {"zeta", 1}, {"beta", 5}, {"alpha", 5}, {"omega", 2}}) {
    DisturbanceEntry e;
    e.name = name;
    e.rank = rank;
    r.add(e);
  }
  EXPECT_EQ(r.names(), (std::vector<std::string>{"zeta", "omega", "alpha", "beta"}));
  EXPECT_EQ(r.choices(), "\"zeta\", \"omega\", \"alpha\", \"beta\"");
}

// ---------------------------------------------------------------------------------------------
// The controllers' common options

TEST(Registries, ControllerCommonOptionsAreTheTable) {
  // The registry's common options are the table's, but "type", in order, with the defaults of
  // a default ControllerConfig.
  const OptionSchema& common = controller_registry().common_options();
  std::size_t n = 0;
  for (const ControllerOption& o : controller_options()) {
    EXPECT_EQ(find_controller_option(o.name), &o) << o.name;
    if (o.flags & ControllerOption::kSelectsEntry) continue;
    ASSERT_LT(n, common.size()) << o.name;
    EXPECT_EQ(common[n].name, o.name);
    EXPECT_EQ(common[n].default_value.describe(), o.default_value().describe()) << o.name;
    ++n;
  }
  EXPECT_EQ(n, common.size());
  EXPECT_EQ(find_controller_option("no_such_option"), nullptr);
  EXPECT_TRUE(ControllerConfig{}.validate(nullptr));
}

ControllerConfig controller_from(const nlohmann::json& j) {
  return controller_config_from_json(JsonView(j, "s.json", "controller"));
}

TEST(Registries, ControllerOptionsReadCheckAndLabel) {
  const ControllerConfig c = controller_from({{"type", "idc"},
                                              {"Kpw", {1, 2, 3, 4, 5, 6}},
                                              {"Kvw", 7},
                                              {"Kpj", 3},
                                              {"tension_distribution", "mid_range"},
                                              {"tension_guard", "null_space_shift"},
                                              {"joint_loop", true},
                                              {"gain_scale", "auto"},
                                              {"gain_margin", 3}});
  EXPECT_EQ(c.type, "idc");
  EXPECT_EQ(c.Kpw, (Vec6() << 1, 2, 3, 4, 5, 6).finished());
  EXPECT_EQ(c.Kvw, Vec6::Constant(7.0));
  EXPECT_EQ(c.Kpj, 3.0);
  EXPECT_EQ(c.Kvj, ControllerConfig{}.Kvj);
  EXPECT_EQ(c.tension_distribution, "mid_range");
  EXPECT_EQ(c.guard, TensionGuard::NullSpaceShift);
  EXPECT_TRUE(c.joint_loop);
  EXPECT_TRUE(c.gain_scale_auto);
  EXPECT_EQ(c.gain_margin, 3.0);
  EXPECT_EQ(controller_label(c), "idc+joint_loop");
  EXPECT_EQ(controller_label(controller_from({{"gain_scale", 0.5}})), "integrated");
  EXPECT_EQ(controller_from({{"gain_scale", 0.5}}).gain_scale, 0.5);
  EXPECT_EQ(controller_label(controller_from({{"type", "joint"}, {"joint_loop", true}})), "joint");
  EXPECT_EQ(controller_label(controller_from({{"type", "integrated"}, {"joint_loop", true}})),
            "integrated");
  // Bad values: the file, the field, what was expected and what was got.
  const std::pair<nlohmann::json, std::vector<std::string>> bad[] = {
      {{{"Kpj", -1}}, {"s.json: controller.Kpj: expected a finite gain >= 0, got -1"}},
      {{{"Kpw", {1, 1, 1, -2, 1, 1}}}, {"controller.Kpw: expected finite gains >= 0, got [1,"}},
      {{{"tension_guard", "x"}}, {"controller.tension_guard", "\"null_space_shift\"", "\"x\""}},
      {{{"tension_distribution", "reference"}}, {"controller.tension_distribution", "allocates"}},
      {{{"tension_distribution", "nope"}},
       {"controller.tension_distribution", "\"exact\"", "nope"}},
      {{{"gain_scale", "fast"}}, {"controller.gain_scale", "\"auto\"", "got \"fast\""}},
      {{{"gain_margin", 0.5}}, {"controller.gain_margin: expected a number in [1, 100], got 0.5"}},
      {{{"joint_loop", 1}}, {"controller.joint_loop"}},
      {{{"Kpj_typo", 1}}, {"Kpj_typo"}}};
  for (const auto& [j, parts] : bad) {
    try {
      controller_from(j);
      ADD_FAILURE() << j.dump() << " accepted";
    } catch (const ConfigError& e) {
      for (const std::string& p : parts)
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  }
  // The same checks for a config built in code.
  ControllerConfig k;
  k.Kvj = -1.0;
  std::string why;
  EXPECT_FALSE(k.validate(&why));
  EXPECT_EQ(why, "Kvj: expected a finite gain >= 0, got -1");
}

}  // namespace
}  // namespace cdpr
