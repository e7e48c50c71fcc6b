// A working scenario for any valid robot by the rules of docs/ROBOTS.md §Studies on every robot
// (`cdpr setup`; scripts/robot_studies.py writes the per-robot study specs from it):
//
// - gains: the paper's (K_pw 1e4, K_vw 1e3, K_pj 2e5, K_vj 2e4 for the KNTU platform, 5 kg,
//   0.033 kg m^2) scaled to the KNTU robot's closed-loop natural frequencies and damping: K_pw,
//   K_vw by m / 5 kg in translation and by I_kk / 0.033 kg m^2 per rotation axis (the inertia
//   about the platform origin G), K_pj, K_vj by m / 5 kg; 6 significant digits;
// - path: r = h = 0.4 x the smallest frame half size from the start pose (home if it holds the
//   platform, else a seeded feasible pose near the centre), T = 4 s sqrt(r / 0.2 m) (the paper
//   helix's peak acceleration); the path enlarged by kSetupPathMargin (r, h x 1.25, T x
//   sqrt(1.25)) must pass the pre-flight path check (exact tension distribution at 100 Hz), else
//   r shrinks by 0.8 until it does;
// - step: kSetupStepMargin x the largest stable RK4 step of the linearised continuous loop
//   (analyse_continuous over the path), at most the paper's 5e-5 s, rounded down to one digit.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "cdpr/model/robot_model.hpp"

namespace cdpr {

inline constexpr double kSetupPathMargin = 1.25;  ///< size headroom of the written path
inline constexpr double kSetupStepMargin = 0.8;   ///< fraction of RK4's largest stable step
inline constexpr double kSetupMaxStep_s = 5e-5;   ///< the paper's step

struct SetupOptions {
  std::string controller = "integrated";
  std::string trajectory = "helix";  ///< helix, hold or point_to_point
};

struct SetupResult {
  nlohmann::json scenario;  ///< the scenario file's content, with its "rules" object
  Vec6 Kpw = Vec6::Zero(), Kvw = Vec6::Zero();
  double Kpj = 0.0, Kvj = 0.0;
  Pose start;
  double radius_m = 0.0, duration_s = 0.0;
  int shrinks = 0;              ///< times the path was shrunk by 0.8 to fit
  double rk4_max_step_s = 0.0;  ///< of the linearised loop over the path
  double dt_s = 0.0;
};

/// The paper's gains scaled to `robot` (the first part of the rules above).
void setup_gains(const RobotModel& robot, Vec6& Kpw, Vec6& Kvw, double& Kpj, double& Kvj);

/// The scenario for `robot`. `robot_field` is what the scenario's "robot" field holds (a path
/// relative to `base_dir`, or the robot object). Throws ConfigError when no path fits.
SetupResult setup_scenario(const RobotModel& robot, const nlohmann::json& robot_field,
                           const std::string& base_dir, const SetupOptions& opt = {});

}  // namespace cdpr
