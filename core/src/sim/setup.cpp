#include "cdpr/sim/setup.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "cdpr/io/scenario_json.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/sim/preflight.hpp"
#include "cdpr/sim/stability.hpp"
#include "cdpr/workspace/workspace.hpp"

namespace cdpr {
namespace {

constexpr double kM0 = 5.0, kI0 = 0.033;                          // the KNTU platform
constexpr double kKpw = 1e4, kKvw = 1e3, kKpj = 2e5, kKvj = 2e4;  // the paper's gains
constexpr double kShrink = 0.8;
constexpr int kMaxShrinks = 30;

double digits(double x, int n) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", n, x);
  return std::stod(b);
}

std::string fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

nlohmann::json vec_json(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }
nlohmann::json vec_json(const Vec6& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) a.push_back(v(i));
  return a;
}

// The path of kind `kind` from `start` with size r (m) and duration T (s).
nlohmann::json path_json(const std::string& kind, const Pose& start, double r, double T) {
  const Eigen::Quaterniond q(start.R_world_platform);
  const nlohmann::json qj = nlohmann::json::array({q.w(), q.x(), q.y(), q.z()});
  if (kind == "hold")
    return {{"type", "hold"}, {"p_m", vec_json(start.p_world)}, {"q_wxyz", qj}, {"duration_s", T}};
  if (kind == "point_to_point")
    return {{"type", "point_to_point"},
            {"p0_m", vec_json(start.p_world)},
            {"q0_wxyz", qj},
            {"p1_m", vec_json(Vec3(start.p_world + Vec3(r, 0.0, r)))},
            {"q1_wxyz", qj},
            {"duration_s", T}};
  return {{"type", "helix"}, {"p0_m", vec_json(start.p_world)},
          {"q0_wxyz", qj},   {"radius_m", r},
          {"height_m", r},   {"duration_s", T}};
}

}  // namespace

void setup_gains(const RobotModel& robot, Vec6& Kpw, Vec6& Kvw, double& Kpj, double& Kvj) {
  const double m = robot.mass_kg();
  const Vec3 c = robot.params().com_platform_m;
  const Mat3 IG = robot.inertia_kg_m2() + m * (c.dot(c) * Mat3::Identity() - c * c.transpose());
  for (int k = 0; k < 3; ++k) {
    Kpw(k) = digits(kKpw * m / kM0, 6);
    Kvw(k) = digits(kKvw * m / kM0, 6);
    Kpw(3 + k) = digits(kKpw * IG(k, k) / kI0, 6);
    Kvw(3 + k) = digits(kKvw * IG(k, k) / kI0, 6);
  }
  Kpj = digits(kKpj * m / kM0, 6);
  Kvj = digits(kKvj * m / kM0, 6);
}

SetupResult setup_scenario(const RobotModel& robot, const nlohmann::json& robot_field,
                           const std::string& base_dir, const SetupOptions& opt) {
  if (opt.trajectory != "helix" && opt.trajectory != "hold" && opt.trajectory != "point_to_point")
    throw ConfigError("setup: trajectory: expected helix, hold or point_to_point, got \"" +
                      opt.trajectory + "\"");
  SetupResult s;
  setup_gains(robot, s.Kpw, s.Kvw, s.Kpj, s.Kvj);

  // Start: home if it holds the platform at rest, else a seeded feasible pose (seed 1) in the
  // central half of the frame box, orientation I.
  std::string start_rule = "the home pose p = 0, R = I (it holds the platform under gravity)";
  if (!check_rest_pose(robot, Pose{}).feasible) {
    const Vec3 half = 0.5 * robot.params().frame_half_extent_m;
    std::vector<Pose> p;
    try {
      p = random_feasible_poses(robot, 1, 1, -half, half, 0.0, Vec6::Zero());
    } catch (const std::exception&) {
      throw ConfigError(
          "setup: the robot holds its platform neither at home nor at any of 1000 seeded "
          "poses in the central half of its frame box");
    }
    s.start = p.front();
    s.start.R_world_platform = Mat3::Identity();
    start_rule =
        "home cannot hold the platform, so the first seeded (seed 1) feasible pose in the "
        "central half of the frame box, R = I";
  }

  nlohmann::json sc;
  sc["name"] = "setup " + robot.name();
  sc["robot"] = robot_field;
  sc["controller"] = {{"type", opt.controller}, {"Kpw", vec_json(s.Kpw)},
                      {"Kvw", vec_json(s.Kvw)}, {"Kpj", s.Kpj},
                      {"Kvj", s.Kvj},           {"tension_distribution", "exact"},
                      {"tension_guard", "none"}};
  sc["plant"] = {{"cable_model", "inertial"}, {"slack_cables", true}};
  sc["simulator"] = {{"dt_s", kSetupMaxStep_s}, {"log_rate_hz", 100}};

  // Path: the paper helix scaled, shrunk until its enlarged copy is feasible.
  const Vec3 h = robot.params().frame_half_extent_m;
  const double a_min = std::min({h.x(), h.y(), h.z()});
  double r = digits(0.4 * a_min, 4);
  const std::string src = "setup " + robot.name();
  for (;; r = digits(r * kShrink, 4), ++s.shrinks) {
    if (s.shrinks > kMaxShrinks)
      throw ConfigError("setup: no " + opt.trajectory + " from the start pose fits the robot's " +
                        "feasible workspace, down to r = " + fmt("%.3g m", r));
    const double big = r * kSetupPathMargin;
    nlohmann::json trial = sc;
    trial["trajectory"] = path_json(opt.trajectory, s.start, big, 4.0 * std::sqrt(big / 0.2));
    const Scenario t = scenario_from_json(trial, src, base_dir);
    if (check_path(robot, t.plant.cables, *t.trajectory, recommended_end_time_s(*t.trajectory))
            .feasible)
      break;
  }
  s.radius_m = r;
  s.duration_s = digits(4.0 * std::sqrt(r / 0.2), 4);
  sc["trajectory"] = path_json(opt.trajectory, s.start, r, s.duration_s);

  // Step: from the linearised loop over this path.
  {
    const Scenario t = scenario_from_json(sc, src, base_dir);
    const ContinuousAnalysis c = analyse_continuous(t);
    if (!(c.max_real_part < 0.0) || !(c.rk4_max_step_s > 0.0))
      throw ConfigError(
          "setup: the linearised closed loop of the scaled gains is unstable "
          "(largest eigenvalue real part " +
          fmt("%.3g 1/s", c.max_real_part) + ")");
    s.rk4_max_step_s = c.rk4_max_step_s;
    const double hs = std::min(kSetupMaxStep_s, kSetupStepMargin * c.rk4_max_step_s);
    const double e = std::pow(10.0, std::floor(std::log10(hs)));
    s.dt_s = digits(std::floor(hs / e * (1 + 1e-9)) * e, 1);
  }
  sc["simulator"]["dt_s"] = s.dt_s;

  const Scenario final_sc = scenario_from_json(sc, src, base_dir);
  const PathCheck pc = check_path(robot, final_sc.plant.cables, *final_sc.trajectory,
                                  recommended_end_time_s(*final_sc.trajectory));
  char buf[900];
  nlohmann::json rules;
  std::snprintf(buf, sizeof buf,
                "the paper's (K_pw 1e4, K_vw 1e3, K_pj 2e5, K_vj 2e4) for the KNTU platform (5 kg, "
                "0.033 kg m^2) scaled to keep its closed-loop natural frequencies and damping: "
                "K_pw, K_vw by m / 5 kg = %.4g in translation and by I_kk / 0.033 kg m^2 per "
                "rotation axis (inertia about G: %.4g, %.4g, %.4g kg m^2), K_pj, K_vj by m / 5 kg "
                "(docs/ROBOTS.md)",
                robot.mass_kg() / kM0, s.Kpw(3) / kKpw * kI0, s.Kpw(4) / kKpw * kI0,
                s.Kpw(5) / kKpw * kI0);
  rules["gains"] = buf;
  rules["start"] = start_rule;
  std::snprintf(
      buf, sizeof buf,
      "%s r = h = %.4g m: 0.4 x the smallest frame half size (%.4g m)%s; T = 4 s x "
      "sqrt(r / 0.2 m) = %.4g s (the paper helix's peak acceleration); the same path "
      "enlarged by %.2f (r, h x %.2f, T x sqrt(%.2f)) passes the exact tension "
      "distribution at 100 Hz over T + 0.5 s; the written one has a smallest tension "
      "slack of %.3g N",
      opt.trajectory.c_str(), r, a_min,
      s.shrinks ? (", shrunk " + std::to_string(s.shrinks) + " times by 0.8 to fit").c_str() : "",
      s.duration_s, kSetupPathMargin, kSetupPathMargin, kSetupPathMargin, pc.min_slack_N);
  rules["trajectory"] = buf;
  std::snprintf(buf, sizeof buf,
                "dt_s = %.1e s: %.2f x the largest stable RK4 step of the linearised continuous "
                "loop (%s controller, 9 frozen poses of the path: %.3g s), at most the paper's "
                "5e-5 s, rounded down to one digit",
                s.dt_s, kSetupStepMargin, opt.controller.c_str(), s.rk4_max_step_s);
  rules["step"] = buf;
  {
    // What the gains leave to the layout: the joint loop's stiffness at home against K_pw
    // (eigenvalues), K_pj sum s s^T in translation, K_pj sum (E x s)(E x s)^T in rotation.
    KinematicsData kin(robot);
    inverse_kinematics(robot, Pose{}, kin);
    const Mat6 JtJ = kin.J.transpose() * kin.J;
    const Mat3 T = s.Kpj * JtJ.topLeftCorner<3, 3>() / s.Kpw(0);
    const Vec3 kr = s.Kpw.tail<3>().cwiseSqrt().cwiseInverse();
    const Mat3 R = kr.asDiagonal() * (s.Kpj * JtJ.bottomRightCorner<3, 3>()) * kr.asDiagonal();
    const Vec3 et = Eigen::SelfAdjointEigenSolver<Mat3>(T).eigenvalues();
    const Vec3 er = Eigen::SelfAdjointEigenSolver<Mat3>(R).eigenvalues();
    std::snprintf(buf, sizeof buf,
                  "joint loop against K_pw at home (eigenvalues): translation K_pj sum s s^T is "
                  "%.3g to %.3g times K_pw, rotation K_pj sum (E x s)(E x s)^T %.3g to %.3g times "
                  "K_pw (KNTU robot on the paper's path: 5.6 to 126 and 0.09 to 0.79)",
                  et(0), et(2), er(0), er(2));
    rules["layout"] = buf;
  }
  rules["log_rate_hz"] = "100 Hz: the rate of the pre-flight path check";
  rules["written_by"] = "cdpr setup (core/src/sim/setup.cpp)";
  sc["description"] = "A " + opt.trajectory + " scaled to " + robot.name() +
                      " by the rules of docs/ROBOTS.md (cdpr setup); \"rules\" gives each number's "
                      "rule.";
  sc["rules"] = rules;
  s.scenario = sc;
  return s;
}

}  // namespace cdpr
