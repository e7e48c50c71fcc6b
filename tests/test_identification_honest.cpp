// Honest identification (issue 18): a log with slack cables is fitted from the applied tensions
// (or the fit says why not), degenerate excitations are failures (library and CLI exit status),
// failed estimates are refused by a scenario, and the calibration chain recovers anchor errors
// and then the dynamic parameters.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "cdpr/ident/identification.hpp"
#include "cdpr/io/ident_csv.hpp"
#include "cdpr/io/ident_json.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/io/sim_output.hpp"
#include "cdpr/kinematics/cable_length.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "cli_util.hpp"

namespace cdpr {
namespace {

// The "as built" robot of results/identification/true_robot.json: every inertial parameter
// differs from the datasheet's (default_robot_params()).
RobotParams as_built() {
  RobotParams p = default_robot_params();
  p.mass_kg = 5.4;
  p.com_platform_m = Vec3(0.01, -0.006, 0.015);
  p.inertia_kg_m2 << 0.038, 0.002, -0.001, 0.002, 0.035, 0.0015, -0.001, 0.0015, 0.03;
  p.cable_density_kg_per_m = 0.009;
  return p;
}

// Relative errors the tests bound: mass, centre of mass (|c - c_true| / |c_true|) and inertia
// (Frobenius norm of the tensor error / of the true tensor).
struct DynErrors {
  double mass, com, inertia;
};
DynErrors errors(const RobotParams& est, const RobotParams& truth) {
  return {std::abs(est.mass_kg / truth.mass_kg - 1.0),
          (est.com_platform_m - truth.com_platform_m).norm() / truth.com_platform_m.norm(),
          (est.inertia_kg_m2 - truth.inertia_kg_m2).norm() / truth.inertia_kg_m2.norm()};
}

std::filesystem::path temp_root() {
  return std::filesystem::temp_directory_path() /
         ("cdpr_ident_honest_" + std::to_string(::getpid()));
}
std::filesystem::path temp_dir(const std::string& name) {
  const auto d = temp_root() / name;
  std::filesystem::create_directories(d);
  return d;
}
// Removes this process's temporary files after the last test.
class TempCleanup : public testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(temp_root(), ec);
  }
};
[[maybe_unused]] testing::Environment* const kCleanup =
    testing::AddGlobalTestEnvironment(new TempCleanup);

// A copy of a CSV without the columns whose name starts with one of `drop`.
void drop_columns(const std::string& in, const std::string& out,
                  const std::vector<std::string>& drop) {
  std::ifstream is(in);
  std::ofstream os(out);
  std::string line;
  std::vector<bool> keep;
  while (std::getline(is, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (keep.empty())
      for (const auto& c : cells) {
        bool k = true;
        for (const auto& d : drop) k = k && c.rfind(d, 0) != 0;
        keep.push_back(k);
      }
    bool first = true;
    for (std::size_t i = 0; i < cells.size(); ++i)
      if (keep[i]) {
        os << (first ? "" : ",") << cells[i];
        first = false;
      }
    os << '\n';
  }
}

// The reviewer's experiment, shortened: the as-built robot under the integrated controller with
// the datasheet model, no tension guard, following an excitation made for the datasheet robot
// with a larger amplitude than its feasibility scaling allows, so commands go below zero and
// the plant slackens those cables.
struct SlackLog {
  std::string path;
  SimResult sim;
};
const SlackLog& slack_log() {
  static const SlackLog log = [] {
    SlackLog l;
    const auto nominal = std::make_shared<const RobotModel>(default_robot_params());
    // Feasible for the datasheet robot with a 0.5 N margin only (instead of t_min = 10 N):
    // the as-built robot's larger inertia then needs more than the cables can pull.
    RobotParams loose = default_robot_params();
    loose.t_min_N = 0.5;
    ExcitationOptions eo;
    eo.duration_s = 4.0;
    eo.base_frequency_hz = 0.75;
    const Excitation ex = make_excitation(RobotModel(loose), eo);
    Scenario sc;
    sc.plant_robot = std::make_shared<const RobotModel>(as_built());
    sc.controller_robot = nominal;
    sc.controller.type = "integrated";
    sc.controller.guard = TensionGuard::None;
    sc.trajectory = ex.trajectory;
    sc.plant.cables = CableOptions{true, false};
    sc.plant.slack_cables = true;
    sc.sim.log_rate_hz = 1000.0;
    sc.sim.t_end_s = eo.duration_s;
    l.sim = simulate(sc);
    l.path = (temp_dir("slack") / "log.csv").string();
    write_log_csv(l.sim, 8, l.path);
    return l;
  }();
  return log;
}

TEST(HonestIdentification, SimulatorLogsAppliedTensions) {
  const SlackLog& l = slack_log();
  ASSERT_EQ(l.sim.status, RunStatus::Ok);
  int clipped = 0;
  double lowest = INFINITY;
  for (const LogRow& row : l.sim.log) {
    // The plant's slack rule: applied = max(command, 0), flagged where they differ.
    EXPECT_EQ(row.applied_tensions_N, VecM(row.tensions_N.cwiseMax(0.0)));
    EXPECT_EQ(row.tension_clipped, row.tensions_N.minCoeff() < 0.0);
    clipped += row.tension_clipped ? 1 : 0;
    lowest = std::min(lowest, row.tensions_N.minCoeff());
  }
  // The experiment must actually slacken cables, or the next tests prove nothing.
  EXPECT_GT(clipped, 10) << "lowest command " << lowest << " N";
}

TEST(HonestIdentification, SlackLogRecoversDynamicsTo1Percent) {
  const SlackLog& l = slack_log();
  const RobotModel nominal(default_robot_params());
  const IdentificationLog log =
      read_identification_log(l.path, 8, true, false, 2, &nominal.t_max_N());
  EXPECT_TRUE(log.applied_tensions);
  EXPECT_GT(log.excluded_slack, 10);
  DynIdOptions o;
  o.cables = CableOptions{true, false};
  IdResult r = identify_dynamics(nominal, log.dynamics, o);
  ASSERT_TRUE(r.success) << r.failure_reason;
  const DynErrors e = errors(r.params, as_built());
  std::printf("slack log: %d samples excluded; errors: mass %.2e, com %.2e, inertia %.2e\n",
              log.excluded_slack, e.mass, e.com, e.inertia);
  EXPECT_LT(e.mass, 0.01);
  EXPECT_LT(e.com, 0.01);
  EXPECT_LT(e.inertia, 0.01);
}

TEST(HonestIdentification, CommandsOnlyLogExcludesSlackByTheCommandSign) {
  // The same log without the applied columns (a log of commands): a command <= 0 means a slack
  // cable, so those samples (and their differentiation windows) are still excluded, and the
  // rest were applied as commanded.
  const SlackLog& l = slack_log();
  const std::string cmd_only = (temp_dir("slack") / "commanded.csv").string();
  drop_columns(l.path, cmd_only, {"ta", "clipped"});
  const RobotModel nominal(default_robot_params());
  const IdentificationLog log = read_identification_log(cmd_only, 8, true, false, 2);
  EXPECT_FALSE(log.applied_tensions);
  EXPECT_GT(log.excluded_slack, 10);
  DynIdOptions o;
  o.cables = CableOptions{true, false};
  const IdResult r = identify_dynamics(nominal, log.dynamics, o);
  ASSERT_TRUE(r.success) << r.failure_reason;
  const DynErrors e = errors(r.params, as_built());
  EXPECT_LT(std::max({e.mass, e.com, e.inertia}), 0.01);
  // Keeping the slack samples fits commands that never acted: with a stated tension sigma
  // (0.1 N) the residuals are far above it and the fit is refused.
  const IdentificationLog all =
      read_identification_log(cmd_only, 8, true, false, 2, &nominal.t_max_N(), false);
  EXPECT_EQ(all.dynamics.size(),
            log.dynamics.size() + static_cast<std::size_t>(log.excluded_slack));
  o.tension_sigma_N = 0.1;
  const IdResult bad = identify_dynamics(nominal, all.dynamics, o);
  EXPECT_FALSE(bad.success);
  EXPECT_NE(bad.failure_reason.find("chi-square"), std::string::npos) << bad.failure_reason;
}

TEST(HonestIdentification, TensionsThatDidNotActAreAFailedFit) {
  // Exact samples, but in every third one cable's logged tension is 40 N below what acted (a
  // command the plant did not apply): no parameter set explains them, and the residual check
  // must say so instead of returning the compromise.
  const RobotModel truth(as_built());
  const RobotModel nominal(default_robot_params());
  ExcitationOptions eo;
  eo.duration_s = 4.0;
  eo.base_frequency_hz = 0.5;
  const Excitation ex = make_excitation(nominal, eo);
  const CableOptions cables{true, false};
  auto samples = synthesize_dynamics(truth, cables, *ex.trajectory, 100.0);
  for (std::size_t k = 0; k < samples.size(); k += 3) samples[k].tensions_N[k % 8] -= 40.0;
  DynIdOptions o;
  o.cables = cables;
  const IdResult r = identify_dynamics(nominal, samples, o);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.failure_reason.find("residual RMS"), std::string::npos) << r.failure_reason;
  // With a stated tension sigma the same data fail the chi-square test.
  o.tension_sigma_N = 0.5;
  const IdResult s = identify_dynamics(nominal, samples, o);
  EXPECT_FALSE(s.success);
  EXPECT_NE(s.failure_reason.find("chi-square"), std::string::npos) << s.failure_reason;
}

// A constant pose: the rigid-body terms that need motion are not seen.
TEST(HonestIdentification, HeldPoseIsAFailedFitAndTheCliExitsNonZero) {
  const RobotModel truth(as_built());
  Pose hold;
  hold.p_world = Vec3(0.1, 0.2, -0.1);
  const auto traj = make_hold(hold, 1.0);
  const CableOptions cables{true, false};
  auto samples = synthesize_dynamics(truth, cables, *traj, 100.0);
  // Tensions within the limits (the same wrench: a null-space shift of W^+ F), so that the log
  // below is not excluded as slack.
  KinematicsData kin(truth);
  for (auto& s : samples) {
    inverse_kinematics(truth, s.pose, kin);
    guard_tensions(-kin.J.transpose(), truth.tension_bounds(), s.tensions_N);
    ASSERT_GE((s.tensions_N - truth.t_min_N()).minCoeff(), -1e-6);
  }
  DynIdOptions o;
  o.cables = cables;
  const IdResult r = identify_dynamics(RobotModel(default_robot_params()), samples, o);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.failure_reason.find("rank"), std::string::npos) << r.failure_reason;
  EXPECT_NE(r.failure_reason.find("Ixx_kg_m2"), std::string::npos) << r.failure_reason;
  // Ceres' messages (if any) are in the result, and the JSON says why it failed.
  const nlohmann::json j = result_to_json(r, "dynamics");
  EXPECT_FALSE(j.at("success").get<bool>());
  EXPECT_EQ(j.at("failure_reason").get<std::string>(), r.failure_reason);

  // The CLI on the same data: exit status 3, "success": false in the output, reason printed.
  const auto dir = temp_dir("held");
  {
    std::ofstream os(dir / "log.csv");
    os.precision(17);
    os << "t_s,x_m,y_m,z_m,qw,qx,qy,qz";
    for (int i = 1; i <= 8; ++i) os << ",t" << i << "_N";
    os << '\n';
    for (const auto& s : samples) {
      os << s.t_s;
      for (int a = 0; a < 3; ++a) os << ',' << s.pose.p_world[a];
      os << ",1,0,0,0";
      for (int i = 0; i < 8; ++i) os << ',' << s.tensions_N[i];
      os << '\n';
    }
  }
  { std::ofstream(dir / "robot.json") << robot_to_json(RobotModel(default_robot_params())).dump(); }
  const test::CliResult c =
      test::run_cdpr("identify log.csv --robot robot.json --out est.json", dir);
  EXPECT_EQ(c.code, 3) << c.out << c.err;
  EXPECT_NE(c.err.find("rank"), std::string::npos) << c.err;
  const nlohmann::json est = nlohmann::json::parse(test::read_file(dir / "est.json"));
  EXPECT_FALSE(est.at("success").get<bool>());
  EXPECT_FALSE(est.at("dynamics").at("success").get<bool>());

  // A scenario refuses those estimates, naming the file and the field.
  const nlohmann::json sc = {{"robot", robot_to_json(RobotModel(default_robot_params()))},
                             {"controller", {{"model", {{"identified", "est.json"}}}}}};
  try {
    scenario_from_json(sc, "test", dir);
    ADD_FAILURE() << "unsuccessful estimates accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("est.json"), std::string::npos) << what;
    EXPECT_NE(what.find("success"), std::string::npos) << what;
  }
}

// A pure translation: no rotation, so no inertia.
TEST(HonestIdentification, PureTranslationIsAFailedFit) {
  const RobotModel nominal(default_robot_params());
  ExcitationOptions eo;
  eo.duration_s = 4.0;
  eo.base_frequency_hz = 0.5;
  eo.translation_only = true;
  const Excitation ex = make_excitation(nominal, eo);
  const CableOptions cables{true, false};
  const auto samples = synthesize_dynamics(RobotModel(as_built()), cables, *ex.trajectory, 100.0);
  DynIdOptions o;
  o.cables = cables;
  const IdResult r = identify_dynamics(nominal, samples, o);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.failure_reason.find("Izz_kg_m2"), std::string::npos) << r.failure_reason;
}

// The chain: 3 mm anchor errors and every dynamic parameter off. Poses measured (exact) along
// the excitation at 400 Hz; lengths with 10 um noise, tensions (the true robot's inverse dynamics)
// with 0.05 N noise, both sigmas stated (so the chi-square checks run too).
TEST(HonestIdentification, ChainRecoversAnchorsThenDynamics) {
  RobotParams tp = as_built();
  std::mt19937_64 rng(18);
  std::normal_distribution<double> g(0.0, 1.0);
  for (auto& a : tp.frame_anchors_m) a += 0.003 * Vec3(g(rng), g(rng), g(rng)).normalized();
  const RobotModel truth(tp);
  const RobotModel nominal(default_robot_params());
  ExcitationOptions eo;
  eo.duration_s = 6.0;
  eo.base_frequency_hz = 0.4;
  const Excitation ex = make_excitation(nominal, eo);
  const CableOptions cables{true, false};
  auto dyn = synthesize_dynamics(truth, cables, *ex.trajectory, 400.0);
  std::vector<KinSample> kin;
  for (auto& s : dyn) {
    KinSample k;
    k.t_s = s.t_s;
    k.pose = s.pose;
    k.L_m = cable_lengths(truth, s.pose);
    for (int i = 0; i < 8; ++i) {
      k.L_m[i] += 1e-5 * g(rng);
      s.tensions_N[i] += 0.05 * g(rng);
    }
    kin.push_back(k);
  }
  KinCalOptions ko;
  ko.length_sigma_m = 1e-5;
  DynIdOptions dopt;
  dopt.cables = cables;
  dopt.tension_sigma_N = 0.05;
  const ChainResult c = identify_chain(nominal, kin, dyn, ko, dopt);
  ASSERT_TRUE(c.success) << c.failure_reason;
  double anchor_err = 0.0;
  for (std::size_t i = 0; i < tp.frame_anchors_m.size(); ++i)
    anchor_err = std::max(anchor_err,
                          (c.kinematics.params.frame_anchors_m[i] - tp.frame_anchors_m[i]).norm());
  EXPECT_LT(anchor_err, 1e-4);
  const DynErrors e = errors(c.dynamics.params, tp);
  std::printf("chain: anchors %.2e m; errors: mass %.2e, com %.2e, inertia %.2e\n", anchor_err,
              e.mass, e.com, e.inertia);
  EXPECT_LT(e.mass, 0.01);
  EXPECT_LT(e.com, 0.01);
  EXPECT_LT(e.inertia, 0.01);
  EXPECT_LT(std::abs(c.dynamics.params.cable_density_kg_per_m / 0.009 - 1.0), 0.01);
  // The dynamic fit ran on the calibrated geometry, not the datasheet's.
  EXPECT_EQ(c.dynamics.params.frame_anchors_m, c.kinematics.params.frame_anchors_m);
  // Why the chain: on the datasheet anchors the same data give an inertia beyond the 1 % target
  // and 10x the chain's error, and the fit still passes its checks (the residual of a wrong
  // geometry looks like noise), so it cannot be left to the checks.
  const IdResult direct = identify_dynamics(nominal, dyn, dopt);
  const DynErrors d = errors(direct.params, tp);
  std::printf("dynamics on the datasheet anchors: success %d, inertia error %.2e (%s)\n",
              direct.success, d.inertia, direct.failure_reason.c_str());
  EXPECT_GT(d.inertia, 0.01);
  EXPECT_GT(d.inertia, 10.0 * e.inertia);
}

// Rotations of 1e-5 / 1e-6 rad leave the inertia barely excited: ceres::Covariance refuses the
// problem (and, at 1e-6, the solve steps through non-finite residuals). Ceres logs both through
// glog; the messages must land in solver_log, not on stderr, and the fit must be a failure.
TEST(HonestIdentification, CeresMessagesAreCapturedAndFailTheFit) {
  const RobotModel nominal(default_robot_params());
  const CableOptions cables{true, false};
  for (double amp : {1e-5, 1e-6}) {
    ExcitationOptions eo;
    eo.duration_s = 4.0;
    eo.base_frequency_hz = 0.5;
    eo.amplitude_rad = Vec3::Constant(amp);
    const Excitation ex = make_excitation(nominal, eo);
    const auto samples = synthesize_dynamics(RobotModel(as_built()), cables, *ex.trajectory, 100.0);
    DynIdOptions o;
    o.cables = cables;
    testing::internal::CaptureStderr();
    const IdResult r = identify_dynamics(nominal, samples, o);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(err, "") << amp;
    EXPECT_FALSE(r.success) << amp;
    EXPECT_FALSE(r.solver_log.empty()) << amp;
    EXPECT_NE(r.failure_reason.find("Covariance"), std::string::npos) << r.failure_reason;
    bool ceres_said_covariance = false;
    for (const auto& line : r.solver_log)
      ceres_said_covariance = ceres_said_covariance || line.find("ovariance") != std::string::npos;
    EXPECT_TRUE(ceres_said_covariance) << amp;
  }
}

}  // namespace
}  // namespace cdpr

namespace cdpr {
namespace {

// A dynamic fit on the wrong anchors is biased but self-consistent, so its own residual checks
// pass. The logged cable lengths give the geometry away: the CLI compares them with the inverse
// kinematics of ROBOT.json at the logged poses and fails the fit above 1 mm RMS.
TEST(HonestIdentification, DynamicFitOnWrongAnchorsFailsTheGeometryCheck) {
  const SlackLog& l = slack_log();
  const auto dir = temp_dir("geometry");
  std::filesystem::copy_file(l.path, dir / "log.csv",
                             std::filesystem::copy_options::overwrite_existing);
  const RobotParams right = default_robot_params();  // the as-built robot's anchors
  const RobotParams wrong = perturb_params(right, 1.0, 1.0, 1.0, 3e-3, 3);
  { std::ofstream(dir / "right.json") << robot_to_json(RobotModel(right)).dump(); }
  { std::ofstream(dir / "wrong.json") << robot_to_json(RobotModel(wrong)).dump(); }

  const test::CliResult ok =
      test::run_cdpr("identify log.csv --robot right.json --out right_est.json", dir);
  EXPECT_EQ(ok.code, 0) << ok.out << ok.err;
  const nlohmann::json e1 = nlohmann::json::parse(test::read_file(dir / "right_est.json"));
  EXPECT_LT(e1.at("dynamics").at("geometry_check").at("length_residual_rms_m").get<double>(), 1e-9);

  const test::CliResult bad =
      test::run_cdpr("identify log.csv --robot wrong.json --out wrong_est.json", dir);
  EXPECT_EQ(bad.code, 3) << bad.out << bad.err;
  EXPECT_NE(bad.err.find("geometry"), std::string::npos) << bad.err;
  const nlohmann::json e2 = nlohmann::json::parse(test::read_file(dir / "wrong_est.json"));
  EXPECT_FALSE(e2.at("success").get<bool>());
  // 3 mm per axis on the frame anchors moves the lengths by millimetres.
  EXPECT_GT(e2.at("dynamics").at("geometry_check").at("length_residual_rms_m").get<double>(), 1e-3);
}

}  // namespace
}  // namespace cdpr
