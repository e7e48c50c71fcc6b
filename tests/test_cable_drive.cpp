// Elastic cables and winch drives (docs/MODEL.md §Elastic cables and winches) against facts
// that do not come from the code under test:
//   static stretch: at rest on a winch the encoders read l with L - l = t l / EA, t the cable
//     tension, and the cable holds the commanded tension (the drum's force balance);
//   reflected inertia: a drum on a cable anchored at a fixed point oscillates at
//     omega^2 = (EA L / l^2) / (J (n/r)^2), J, n, r as given (the linearised spring over the
//     motor inertia seen through the gear and the drum);
//   energy: platform, springs and drums conserve energy up to what the dampers, the friction,
//     the motors and the wound-off strain energy take out, to the integrator's order;
//   limits: an inextensible "elastic" cable on the ideal drive reproduces the rigid plant, and
//     EA -> infinity converges to it (1e-9 m at EA = 1e14 N);
//   sag: weightless catenaries are the straight elastic cables; a cable without equilibrium
//     is flagged, with finite forces;
//   the step: with stiff drums the simulator takes h <= 1/(fastest rate) and stays stable;
//   bad input: each invalid field is named with its file.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/cable_drive.hpp"
#include "cdpr/dynamics/plant.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/sim/simulation.hpp"

namespace cdpr {
namespace {

const std::string kStudies = std::string(CDPR_SOURCE_DIR) + "/studies";

// The IDC law, keeping each measurement (the encoder lengths) and command.
struct Seen {
  VecM L, t;
};
std::vector<Seen>& seen() {
  static std::vector<Seen> s;
  return s;
}
class RecordingIdc final : public Controller {
 public:
  RecordingIdc(const RobotModel& m, const ControllerConfig& c) : Controller(m, c) {}
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    begin_step(y, ref, true);
    Vec6 F = gravity_wrench(y, ref, true);
    add_workspace_pd(y, ref, F);
    add_idc_feedforward(y, ref, F);
    distribute(F);
    const ControlOutput& out = finish();
    seen().push_back({y.L, out.tensions_N});
    return out;
  }
};
void register_recorder() {
  static const bool done = [] {
    ControllerEntry e;
    e.name = "test_drive_recorder";
    e.description = "IDC that records its measurements (test_cable_drive)";
    e.make = [](const RobotModel& m, const ControllerConfig& c) {
      return std::unique_ptr<Controller>(new RecordingIdc(m, c));
    };
    controller_registry().add(e);
    return true;
  }();
  (void)done;
}

nlohmann::json base_scenario() {
  return {{"robot", "robots/kntu_cdrpm.json"},
          {"controller", {{"type", "integrated"}}},
          {"trajectory", {{"type", "helix"}}},
          {"plant", {{"cable_model", "inertial"}}},
          {"simulator", {{"dt_s", 5e-5}, {"t_end_s", 1.0}, {"log_rate_hz", 1000}}}};
}

Scenario make(const nlohmann::json& j) { return scenario_from_json(j, "test.json", kStudies); }

double max_position_difference(const SimResult& a, const SimResult& b) {
  EXPECT_EQ(a.log.size(), b.log.size());
  double d = 0.0;
  for (std::size_t k = 0; k < std::min(a.log.size(), b.log.size()); ++k)
    d = std::max(d, (a.log[k].actual.p_world - b.log[k].actual.p_world).norm());
  return d;
}

TEST(CableDrive, StaticStretchIsTensionTimesLengthOverEA) {
  register_recorder();
  const double EA = 2e5;
  nlohmann::json j = base_scenario();
  j["controller"]["type"] = "test_drive_recorder";
  j["trajectory"] = {{"type", "hold"}, {"p_m", {0.05, -0.1, -0.1}}};
  j["plant"] = {{"cable_model", "elastic"},
                {"drive", "winch"},
                {"cable_EA_N", EA},
                {"cable_damping_N_s", 500.0},
                {"winch",
                 {{"inertia_kg_m2", 2e-4},
                  {"gear_ratio", 3.0},
                  {"drum_radius_m", 0.05},
                  {"viscous_N_m_s", 1e-4}}}};
  j["simulator"]["t_end_s"] = 3.0;
  seen().clear();
  const SimResult r = simulate(make(j));
  ASSERT_EQ(r.status, RunStatus::Ok) << r.report();
  ASSERT_FALSE(r.log.empty());
  const LogRow& last = r.log.back();  // at rest: the transients of the start have died out
  const Seen& y = seen().back();
  for (int i = 0; i < last.L_m.size(); ++i) {
    const double t = last.applied_tensions_N[i];  // the cable's own tension
    EXPECT_NEAR(t, last.tensions_N[i], 1e-6 * t) << "drum force balance, cable " << i;
    EXPECT_NEAR(last.L_m[i] - y.L[i], t * y.L[i] / EA, 1e-9 * last.L_m[i]) << "cable " << i;
    EXPECT_GT(last.L_m[i] - y.L[i], 1e-4);  // stretched by ~ 50 N * 1.5 m / 2e5 N
  }
}

TEST(CableDrive, DrumOscillatesAtTheReflectedInertia) {
  DriveModel dm;
  dm.elastic = true;
  dm.winch = true;
  dm.elasticity.EA_N = 1e4;
  dm.winch_params.inertia_kg_m2 = 2e-4;
  dm.winch_params.gear_ratio = 4.0;
  dm.winch_params.drum_radius_m = 0.04;
  const int m = 8;
  const CableDrives drives(m, dm);
  const double J = 2e-4, n = 4.0, r = 0.04;
  const double mw = J * (n / r) * (n / r);  // the motor's kinetic energy J (n ldot / r)^2 / 2
  const VecM L = VecM::Constant(m, 1.0), Ldot = VecM::Zero(m), u = VecM::Constant(m, 50.0);
  const double EA = dm.elasticity.EA_N;
  const double l_eq = EA * L[0] / (EA + u[0]);  // EA (L - l)/l = u
  const double omega = std::sqrt(EA * L[0] / (l_eq * l_eq) / mw);
  DriveStateVec z(2 * m);
  z.head(m).setConstant(l_eq + 1e-7);
  z.tail(m).setZero();
  // The drum state alone: x (the platform) does not move.
  const double T = 2.0 * M_PI / omega, h = T / 2000.0;
  VecM t(m), F(m);
  const VecM zero = VecM::Zero(m);
  StateVec x = StateVec::Zero();
  x[3] = 1.0;
  auto f = [&](double, const StateVec&, const DriveStateVec& zs, StateVec& dx, DriveStateVec& dz) {
    drives.tensions(L, Ldot, zs, t);
    drives.motor_forces(u, zero, F);
    drives.drum_rates(t, F, zs, dz);
    dx.setZero();
  };
  // Upward zero crossings of l - l_eq over ten periods.
  std::vector<double> crossings;
  double prev = z[0] - l_eq;
  for (int k = 0; k < 20000; ++k) {
    rk4_step(x, z, k * h, h, f);
    const double cur = z[0] - l_eq;
    if (prev < 0.0 && cur >= 0.0) crossings.push_back((k + prev / (prev - cur)) * h);
    prev = cur;
  }
  ASSERT_GE(crossings.size(), 8u);
  const double period =
      (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  EXPECT_NEAR(period, T, 1e-5 * T);
  EXPECT_NEAR(drives.drum_kinetic_energy(DriveStateVec::Constant(2 * m, 0.3)),
              m * 0.5 * J * std::pow(n * 0.3 / r, 2), 1e-12);
}

// Energy of platform + springs + drums with the power the drive takes out integrated
// (trapezoid) along the motion: the residual shrinks with the step.
double energy_residual(double h, double* swing) {
  RobotParams p = default_robot_params();
  const RobotModel robot(p);
  const Plant plant(robot, CableOptions{});
  DriveModel dm;
  dm.elastic = true;
  dm.winch = true;
  dm.elasticity = {5e4, 50.0};
  dm.winch_params.inertia_kg_m2 = 1e-4;
  dm.winch_params.gear_ratio = 3.0;
  dm.winch_params.drum_radius_m = 0.05;
  dm.winch_params.viscous_N_m_s = 2e-4;
  dm.winch_params.coulomb_N_m = 0.02;
  const int m = robot.num_cables();
  const CableDrives drives(m, dm);
  DynamicsData d(robot);
  const VecM u = VecM::LinSpaced(m, 40.0, 80.0);
  const VecM zero = VecM::Zero(m);
  Pose home;
  home.p_world = Vec3(0.05, -0.1, -0.1);
  inverse_kinematics(robot, home, d.kin);
  StateVec x = pack(PlantState::at_rest(home));
  DriveStateVec z(2 * m);
  drives.initial_state(d.kin.L, zero, u, z);
  z.head(m) *= 0.9995;  // a little tighter than at rest: the platform and drums start moving
  VecM t(m), F(m);
  auto f = [&](double, const StateVec& xs, const DriveStateVec& zs, StateVec& dx,
               DriveStateVec& dz) {
    const PlantState s = unpack(xs);
    plant.derivative(xs, s.pose(), s.twist(), zs, drives, u, zero, Vec6::Zero(), d, dx, dz, t, F,
                     false);
  };
  auto energy = [&](const StateVec& xs, const DriveStateVec& zs, double& p_out) {
    const PlantState s = unpack(xs);
    inverse_kinematics(robot, s.pose(), d.kin);
    const VecM Ldot = d.kin.J * s.twist();
    drives.motor_forces(u, zero, F);
    p_out = drives.power_out(d.kin.L, Ldot, F, zs);
    drives.tensions(d.kin.L, Ldot, zs, t);
    EXPECT_GT(t.minCoeff(), 0.0);  // every cable taut: the energy identity is exact
    const double ke = kinetic_energy(robot, CableOptions{}, s.pose(), s.twist(), d.kin);
    const double pe = -robot.mass_kg() * robot.gravity_m_s2().dot(s.p_world);
    return ke + pe + drives.spring_energy(d.kin.L, zs) + drives.drum_kinetic_energy(zs);
  };
  double p0;
  const double E0 = energy(x, z, p0);
  double work = 0.0, emin = E0, emax = E0;
  const int n = static_cast<int>(std::lround(0.2 / h));
  for (int k = 0; k < n; ++k) {
    rk4_step(x, z, k * h, h, f);
    double p1;
    const double E = energy(x, z, p1);
    work += 0.5 * h * (p0 + p1);
    p0 = p1;
    emin = std::min(emin, E);
    emax = std::max(emax, E);
  }
  double p_end;
  const double E1 = energy(x, z, p_end);
  *swing = emax - emin;
  return std::abs(E1 - E0 + work);
}

TEST(CableDrive, EnergyBalanceWithSpringsDampersAndDrums) {
  double swing1, swing2;
  const double r1 = energy_residual(2e-5, &swing1);
  const double r2 = energy_residual(1e-5, &swing2);
  EXPECT_GT(swing1, 1e-3);  // the motion exchanges energy
  EXPECT_LT(r2, 1e-5 * swing2);
  EXPECT_GT(r1 / r2, 3.5);  // the trapezoid's second order
}

TEST(CableDrive, InextensibleElasticCableOnTheIdealDriveIsTheRigidPlant) {
  nlohmann::json j = base_scenario();
  const SimResult rigid = simulate(make(j));
  j["plant"]["cable_model"] = "elastic_inertial";  // the robot file has no cable_EA_N: infinite
  const SimResult inext = simulate(make(j));
  EXPECT_LT(max_position_difference(rigid, inext), 1e-12);
  j["plant"]["cable_EA_N"] = 1e14;
  const SimResult stiff = simulate(make(j));
  EXPECT_LT(max_position_difference(rigid, stiff), 1e-9);
  j["plant"]["cable_EA_N"] = 1e6;  // a real stiffness does change the run
  const SimResult soft = simulate(make(j));
  EXPECT_GT(max_position_difference(rigid, soft), 1e-7);
}

TEST(CableDrive, StiffDrumsShortenTheStepAndStayStable) {
  nlohmann::json j = base_scenario();
  j["plant"] = {{"cable_model", "elastic"},
                {"drive", "winch"},
                {"cable_EA_N", 3e5},
                {"cable_damping_N_s", 100.0},
                {"winch", {{"inertia_kg_m2", 1e-5}, {"gear_ratio", 3.0}, {"drum_radius_m", 0.1}}}};
  j["simulator"]["t_end_s"] = 0.05;
  const Scenario sc = make(j);
  const SimResult r = simulate(sc);
  ASSERT_EQ(r.status, RunStatus::Ok) << r.report();
  // K_vj / m_w = 2e4 / (1e-5 * 900) = 2.2e6 1/s bounds the step from above.
  EXPECT_LT(r.plant_step_s, 1.0 / 2.2e6);
  EXPECT_LT(r.metrics.max_position_m, 1e-3);
}

// Sag (docs/MODEL.md §Elastic catenary) with weightless cables is the straight elastic cable:
// the same run to the catenary solver's tolerance.
TEST(CableDrive, WeightlessCatenaryIsTheStraightElasticCable) {
  nlohmann::json j = base_scenario();
  j["controller"]["type"] = "joint";  // stable on winches (the loop is collocated)
  j["controller"]["stretch_compensation_EA_N"] = 2e5;
  j["plant"] = {
      {"cable_model", "elastic"},
      {"drive", "winch"},
      {"cable_EA_N", 2e5},
      {"winch", {{"inertia_kg_m2", 1.527e-3}, {"gear_ratio", 3.0}, {"drum_radius_m", 0.1}}}};
  j["simulator"]["t_end_s"] = 0.5;
  Scenario sc = make(j);
  RobotParams p = sc.plant_robot->params();
  p.cable_density_kg_per_m = 0.0;
  sc.plant_robot = std::make_shared<const RobotModel>(p);
  sc.controller_robot = sc.plant_robot;
  const SimResult straight = simulate(sc);
  ASSERT_EQ(straight.status, RunStatus::Ok) << straight.report();
  sc.plant.cables.sag = true;
  const SimResult sag = simulate(sc);
  ASSERT_EQ(sag.status, RunStatus::Ok) << sag.report();
  EXPECT_LT(max_position_difference(straight, sag), 1e-9);
  // With the robot's own cable weight the catenary differs.
  sc.plant_robot = make(j).plant_robot;
  sc.controller_robot = sc.plant_robot;
  const SimResult heavy = simulate(sc);
  EXPECT_GT(max_position_difference(straight, heavy), 1e-8);
}

TEST(CableDrive, SaggingCableWithoutEquilibriumIsFlagged) {
  const RobotModel robot(default_robot_params());
  DriveModel dm;
  dm.elastic = dm.winch = dm.sag = true;  // inextensible: a cable shorter than its chord
  dm.weight_N_per_m = 0.07;
  dm.winch_params.inertia_kg_m2 = 1e-3;
  const int m = robot.num_cables();
  const CableDrives drives(m, dm);
  KinematicsData kin(robot);
  Pose home;
  inverse_kinematics(robot, home, kin);
  DriveStateVec z(2 * m);
  z.head(m) = 0.99 * kin.L;
  z.tail(m).setZero();
  Vec6 w;
  VecM tA(m);
  drives.catenary_wrench(kin, VecM::Constant(m, 50.0), z, w, tA);
  EXPECT_TRUE(drives.failed());
  EXPECT_TRUE(w.allFinite());
  EXPECT_TRUE(tA.allFinite());
}

// IDC on a heavy winch (WireX's drum, 1.37 kg along each cable) at the paper's gains diverges,
// and at a tenth of the step just the same: the non-collocated loop is unstable, not RK4.
TEST(CableDrive, IdcOnHeavyWinchesDivergesAtAnyStep) {
  nlohmann::json j = base_scenario();
  j["controller"]["type"] = "idc";
  j["plant"] = {
      {"cable_model", "elastic"},
      {"drive", "winch"},
      {"cable_EA_N", 1e5},
      {"cable_damping_N_s", 100.0},
      {"winch", {{"inertia_kg_m2", 1.527e-3}, {"gear_ratio", 3.0}, {"drum_radius_m", 0.1}}}};
  j["simulator"]["t_end_s"] = 0.3;
  double t_div[2];
  for (int k = 0; k < 2; ++k) {
    j["simulator"]["dt_s"] = k == 0 ? 5e-5 : 5e-6;
    const SimResult r = simulate(make(j));
    EXPECT_EQ(r.status, RunStatus::Diverged);
    t_div[k] = r.t_diverged_s;
  }
  EXPECT_NEAR(t_div[0], t_div[1], 0.1 * t_div[1]);  // the same growth, step for step
}

void expect_config_error(const std::function<void()>& f, const std::string& a,
                         const std::string& b) {
  try {
    f();
    ADD_FAILURE() << "no error, expected one naming " << a << " and " << b;
  } catch (const ConfigError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find(a), std::string::npos) << w;
    EXPECT_NE(w.find(b), std::string::npos) << w;
  }
}

TEST(CableDrive, BadInputsAreNamed) {
  nlohmann::json robot;
  {
    std::ifstream in(kStudies + "/robots/kntu_cdrpm.json");
    in >> robot;
  }
  auto robot_with = [&](const char* key, const nlohmann::json& v) {
    nlohmann::json r = robot;
    r[key] = v;
    return [r] { robot_from_json(r, "bad_robot.json"); };
  };
  expect_config_error(robot_with("cable_EA_N", 0.0), "bad_robot.json", "cable_EA_N");
  expect_config_error(robot_with("cable_EA_N", -5.0), "bad_robot.json", "cable_EA_N");
  expect_config_error(robot_with("cable_damping_N_s", -1.0), "bad_robot.json", "cable_damping_N_s");
  expect_config_error(robot_with("winch", {{"drum_radius_m", 0.0}}), "bad_robot.json",
                      "winch.drum_radius_m");
  expect_config_error(robot_with("winch", {{"inertia_kg_m2", -1e-3}}), "bad_robot.json",
                      "winch.inertia_kg_m2");
  expect_config_error(robot_with("winch", {{"torque_limit_N_m", 0.0}}), "bad_robot.json",
                      "winch.torque_limit_N_m");
  expect_config_error(robot_with("winch", {{"gear_ratio", 3.0}, {"radius", 1.0}}), "bad_robot.json",
                      "radius");

  auto scenario_with = [&](const nlohmann::json& plant) {
    nlohmann::json j = base_scenario();
    j["plant"] = plant;
    return [j] { make(j); };
  };
  expect_config_error(scenario_with({{"cable_model", "elastic"}, {"cable_EA_N", -1.0}}),
                      "test.json", "plant.cable_EA_N");
  expect_config_error(scenario_with({{"cable_model", "elastic"}, {"cable_damping_N_s", -1.0}}),
                      "test.json", "plant.cable_damping_N_s");
  expect_config_error(
      scenario_with({{"cable_model", "elastic"}, {"winch", {{"drum_radius_m", -0.1}}}}),
      "test.json", "plant.winch.drum_radius_m");
  expect_config_error(scenario_with({{"cable_model", "inertial"}, {"drive", "winch"}}), "test.json",
                      "needs an elastic cable model");
  expect_config_error(scenario_with({{"cable_model", "elastic"}, {"drive", "winch"}}), "test.json",
                      "finite cable_EA_N");
  expect_config_error(
      scenario_with({{"cable_model", "elastic"}, {"drive", "winch"}, {"cable_EA_N", 1e5}}),
      "test.json", "winch.inertia_kg_m2");
  expect_config_error(scenario_with({{"cable_model", "elastic"}, {"drive", "motor"}}), "test.json",
                      "plant.drive");
  expect_config_error(scenario_with({{"cable_model", "elastic"}, {"coulomb_smoothing_m_s", 0.0}}),
                      "test.json", "plant.coulomb_smoothing_m_s");
  expect_config_error(scenario_with({{"cable_density_kg_per_m", -0.01}}), "test.json",
                      "plant.cable_density_kg_per_m");
  {
    nlohmann::json j = base_scenario();
    j["controller"]["stretch_compensation_EA_N"] = -1.0;
    expect_config_error([j] { make(j); }, "test.json", "controller.stretch_compensation_EA_N");
  }
}

}  // namespace
}  // namespace cdpr
