// `cdpr robot`: validate a robot file and print its summary: per-cable limits, the cable lengths
// at the home pose against their limits, the condition number of W there, and whether the home
// pose can hold the platform's weight (exact tension distribution of the gravity wrench, and its
// tension slack).
#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "caspr_import.hpp"
#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "cdpr/workspace/workspace.hpp"
#include "cli.hpp"
#include "study_feasibility.hpp"

namespace cdpr::cli {
namespace {

struct RobotArgs {
  std::string robot;
  bool json = false;
  CLI::App* import = nullptr;
  std::string from, model_dir, out;
  CasprImportOptions caspr;
};

// `cdpr robot import --from caspr MODEL_DIR --out ROBOT.json`: exit 0 written, 1 bad input,
// 4 a model the format cannot represent (the reason on stderr).
int run_import(const RobotArgs& a) {
  prepare_output("--out", a.out, OutputKind::File);
  // The model's own XML files are inputs: writing the robot over one would destroy it.
  std::error_code ec;  // an unreadable folder: the import's own error
  for (const auto& e : std::filesystem::directory_iterator(a.model_dir, ec)) {
    const std::string n = e.path().filename().string();
    for (const std::string suffix : {"_bodies.xml", "_cables.xml"})
      if (n.size() > suffix.size() &&
          n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
        refuse_input_as_output("--out", a.out, e.path().string(), "model file");
  }
  Json j;
  try {
    j = import_caspr_model(a.model_dir, a.caspr);
  } catch (const CasprRefusal& e) {
    std::fprintf(stderr, "cdpr: refused: %s: %s\n", a.model_dir.c_str(), e.what());
    return 4;
  }
  write_file_atomic(a.out, robot_file_text(j));
  std::printf("%s: %s, %zu cables, from %s\n", a.out.c_str(), j["name"].get<std::string>().c_str(),
              j["cables"].size(), a.model_dir.c_str());
  return 0;
}

// Cables that share an anchor with an earlier cable (frame or platform side).
int shared_anchors(const Mat3M& anchors) {
  int n = 0;
  for (int i = 0; i < anchors.cols(); ++i)
    for (int j = 0; j < i; ++j)
      if ((anchors.col(i) - anchors.col(j)).norm() < 1e-9) {
        ++n;
        break;
      }
  return n;
}

int run_robot(const RobotArgs& a) {
  if (a.import->parsed()) return run_import(a);
  if (a.robot.empty()) throw UsageError("ROBOT.json is required");
  const RobotModel robot = load_robot(a.robot);
  if (a.json) {
    std::cout << robot_to_json(robot).dump(2) << "\n";
    return 0;
  }
  const int m = robot.num_cables();
  KinematicsData kd(robot);
  inverse_kinematics(robot, Pose{}, kd);
  const Mat6M W = -kd.J.transpose();
  const TensionBounds& tb = robot.tension_bounds();

  std::printf("%s: valid\n  name: %s\n", a.robot.c_str(), robot.name().c_str());
  if (!robot.params().source.empty()) std::printf("  source: %s\n", robot.params().source.c_str());
  for (const std::string& note : robot.params().notes) std::printf("  note: %s\n", note.c_str());
  std::printf("  cables: %d (%d share a frame anchor, %d a platform anchor with another)\n", m,
              shared_anchors(robot.frame_anchors()), shared_anchors(robot.platform_anchors()));
  std::printf("  mass: %g kg\n", robot.mass_kg());

  // Cables are numbered from 1, as in the log columns and fits; the JSON path is 0-based.
  std::printf(
      "  cable  json         t_min_N  t_max_N  diameter_mm  length_min_m  length_max_m  "
      "L_home_m  in_range\n");
  int outside = 0;
  std::string outside_names;
  for (int i = 0; i < m; ++i) {
    const double L = kd.L[i], lo = robot.length_min_m()[i], hi = robot.length_max_m()[i];
    const bool in = L >= lo && L <= hi;
    outside += in ? 0 : 1;
    if (!in) outside_names += (outside_names.empty() ? "" : ", ") + cable_name(i);
    char hi_s[32];
    if (std::isfinite(hi))
      std::snprintf(hi_s, sizeof hi_s, "%.4f", hi);
    else
      std::snprintf(hi_s, sizeof hi_s, "none");
    const std::string json = "cables[" + std::to_string(i) + "]";
    std::printf("  %5d  %-11s  %7g  %7g  %11g  %12.4f  %12s  %8.4f  %s\n", i + 1, json.c_str(),
                tb.lo[i], tb.hi[i], 1e3 * robot.cable_diameter_m()[i], lo, hi_s, L,
                in ? "yes" : "NO");
  }
  std::printf("  cable lengths at home: %s\n",
              outside == 0
                  ? "all within their limits"
                  : (std::to_string(outside) + " outside their limits: " + outside_names).c_str());

  const Eigen::JacobiSVD<Mat6M> svd(W);
  const auto sv = svd.singularValues();
  std::printf("  condition number of W at home: %.4g (singular values %.4g to %.4g)\n",
              sv[0] / sv[5], sv[5], sv[0]);

  // Holding the platform still at home: W t = G, t within each cable's bounds (the same check
  // refuses a study that starts at an infeasible home).
  const Vec6 G = robot.gravity_wrench(Mat3::Identity());
  const study::HomeHold hold = study::hold_at_home(robot);
  const TdResult& r = hold.td;
  VecM t = hold.tensions_N;
  const bool feasible = hold.feasible;
  std::printf("  home pose under gravity: %s (exact distribution: %s",
              feasible ? "feasible" : "INFEASIBLE", to_string(r.status));
  if (feasible) {
    // Feasible: every tension is within the distribution's tolerance of its bounds. One that is
    // on its bound to that tolerance prints as the bound
    // (IPAnema 1's lowest is 0 N, computed as -1.4e-14 N).
    const double tol = detail::bound_tolerance(tb);
    for (int i = 0; i < t.size(); ++i)
      if (std::abs(t[i] - tb.lo[i]) <= tol)
        t[i] = tb.lo[i];
      else if (std::abs(t[i] - tb.hi[i]) <= tol)
        t[i] = tb.hi[i];
    std::printf(", tensions %.4g to %.4g N)\n", t.minCoeff(), t.maxCoeff());
  } else {
    std::printf(", bound violation %.4g N)\n", r.bound_violation_N);
  }
  const double slack = tension_slack(W, G, tb);
  if (std::isfinite(slack))
    std::printf("  tension slack at home: %.4g N (%s)\n", slack,
                slack > 0 ? "some distribution keeps every cable this far inside both its bounds"
                          : "no distribution keeps every cable within its bounds");
  else
    std::printf("  tension slack at home: not computed (m = %d; the exact slack needs m <= 10)\n",
                m);
  const bool closure = m <= 10 && wrench_closure(W);
  std::printf("  wrench closure at home: %s\n",
              m > 10 ? "not computed (m > 10)"
              : closure
                  ? "yes (any wrench near home can be produced with tensions scaled up)"
                  : "no (suspended or one-sided layout: poses are feasible only under gravity)");
  if (!feasible)
    std::fprintf(stderr, "warning: %s: the home pose is infeasible\n", a.robot.c_str());
  return 0;
}

Action configure(CLI::App& app) {
  auto a = std::make_shared<RobotArgs>();
  app.add_option("ROBOT.json", a->robot, "robot file")->check(CLI::ExistingFile);
  app.add_flag("--json", a->json, "print the normalised robot as JSON");

  a->import = app.add_subcommand("import", "convert another tool's robot model into a robot file");
  describe(*a->import,
           "cdpr robot import --from caspr MODEL_DIR --out ROBOT.json [--cable-set ID] "
           "[--name NAME] [--origin TEXT]",
           "Reads a CASPR model folder (its *_bodies.xml and *_cables.xml) and writes the robot\n"
           "file: one rigid link on a SPATIAL_* joint, cables each from one base point to one\n"
           "platform point, 7 to 12 of them. The home pose is CASPR's initial pose; the file's\n"
           "notes say what was assumed. A model the format cannot represent (several links, a\n"
           "joint of fewer degrees of freedom, a cable through more points, a screw-driven winch\n"
           "pulley, another cable model, too few cables) is refused with the reason on stderr,\n"
           "exit status 4. docs/ROBOTS.md §Importing CASPR models.");
  a->import->add_option("--from", a->from, "the model's tool")
      ->required()
      ->check(one_of({"caspr"}));
  a->import->add_option("MODEL_DIR", a->model_dir, "model folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  a->import->add_option("--out", a->out, "robot file to write")->required();
  // An empty value would silently mean the default: refused.
  const CLI::Validator non_empty(
      [](std::string& s) {
        return s.empty() ? std::string("expected a non-empty value, got \"\"") : "";
      },
      "");
  a->import
      ->add_option("--cable-set", a->caspr.cable_set,
                   "cable set id (default: the model's default_cable_set)")
      ->check(non_empty);
  a->import->add_option("--name", a->caspr.name, "robot name (default: the folder's name)")
      ->check(non_empty);
  a->import->add_option("--origin", a->caspr.origin,
                        "text appended to the source field, e.g. the repository and commit");
  return [a] { return run_robot(*a); };
}

const CommandRegistrar reg(
    {"robot", "validate a robot JSON file and print a summary",
     "cdpr robot ROBOT.json [--json]\n"
     "       cdpr robot import --from caspr MODEL_DIR --out ROBOT.json [options]",
     "Loads the robot with full validation (errors name the field) and prints, at the home pose\n"
     "(p = 0, R = I): each cable's tension and length limits and its length, the condition\n"
     "number of W, whether the exact tension distribution can hold the platform's weight within\n"
     "every cable's bounds, the tension slack, and whether the layout has wrench closure.\n"
     "An infeasible home pose is a warning on stderr, not an error.",
     configure});

}  // namespace
}  // namespace cdpr::cli
