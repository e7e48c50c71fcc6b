// Pre-flight checks of a scenario, before any run: `cdpr check`, and the summary `cdpr simulate`
// and `cdpr study` print first (docs/MODEL.md §Pre-flight).
//
// - Path: the wrench the cables must supply for the reference, M a + H + G of the plant robot
//   (its cable model) at the reference's pose, twist and acceleration, produced by the exact
//   tension distribution within every cable's bounds, and every cable length within its range,
//   at 100 Hz over [0, t_end] plus every waypoint of the trajectory. A failure names the first
//   sample, its pose and the cable whose bound is violated most.
// - Start: the run's first pose (the reference at t = 0 with simulator.initial_offset) holds the
//   platform at rest under gravity.
// - Step: continuous control, the RK4 step is below the largest stable RK4 step of the
//   linearised closed loop (stability.hpp); sampled control, the loop at its rate has spectral
//   radius below 1 (skipped when that costs more than kPreflightMaxSampledSteps RK4 steps).
// - Divergence: the bounds of simulator.divergence exceed the run's initial error (the
//   initial offset), else the run stops at its first step.
#pragma once

#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "cdpr/dynamics/dynamics.hpp"
#include "cdpr/sim/scenario.hpp"

namespace cdpr {

/// The path's wrench feasibility (first failure only).
struct PathCheck {
  bool feasible = true;
  int samples = 0;
  double t_s = 0.0;              ///< first infeasible sample
  Pose pose;                     ///< its reference pose
  int cable = -1;                ///< 0-based index of the worst cable
  bool length = false;           ///< a length limit (else a tension bound)
  double value = 0.0;            ///< the cable's tension (N) or length (m) there
  double bound = 0.0;            ///< the bound it violates
  double min_slack_N = 0.0;      ///< smallest tension slack over the feasible samples (m <= 10)
  double max_excursion_m = 0.0;  ///< largest |p(t) - p(0)|
  /// "leaves the feasible workspace at t = 2.90 s, p = (-1.10, 0.20, 1.00) m: cable 4
  /// (cables[3]) would need -4.1 N" (empty when feasible).
  std::string message() const;
};

/// The most samples of a path check (about 0.1 s): a longer path is sampled more sparsely.
inline constexpr double kPreflightMaxSamples = 2e4;
/// Checks `traj` on `robot` over [0, t_end_s] at `rate_hz` plus the waypoints (at most
/// kPreflightMaxSamples of each).
PathCheck check_path(const RobotModel& robot, const CableOptions& cables, const Trajectory& traj,
                     double t_end_s, double rate_hz = 100.0);

/// Whether `pose` holds the platform at rest under gravity (exact distribution, lengths).
/// Fills a PathCheck-like record with t = 0.
PathCheck check_rest_pose(const RobotModel& robot, const Pose& pose);

/// A sampled analysis costs poses x 24 (1 + delay) x substeps RK4 steps; above this it is skipped.
inline constexpr double kPreflightMaxSampledSteps = 2e6;

struct StepCheck {
  bool ok = true;
  bool analysed = false;  ///< false: skipped (cost) or the analysis failed
  bool sampled = false;
  double dt_s = 0.0;
  double rk4_max_step_s = 0.0;   ///< continuous
  double max_real_part = 0.0;    ///< continuous: > 0 is an unstable loop
  double rate_hz = 0.0;          ///< sampled
  double spectral_radius = 0.0;  ///< sampled
  /// gain_scale "auto": the rule's scale at the run's rate (NaN: not "auto", or not analysed)
  double auto_gain_scale = std::numeric_limits<double>::quiet_NaN();
  std::string note;  ///< why skipped, or the problem
};
StepCheck check_step(const Scenario& sc);

struct Preflight {
  PathCheck path;
  PathCheck start;
  StepCheck step;
  bool divergence_ok = true;
  std::string divergence_note;
  bool clean() const { return path.feasible && start.feasible && step.ok && divergence_ok; }
  /// Every problem, one sentence each (empty when clean).
  std::vector<std::string> problems() const;
  /// A hint for each problem (what to change).
  std::vector<std::string> hints() const;
  /// "clean", or the problems' short tags joined with '+': "workspace", "start", "step",
  /// "divergence" (the runs.csv column).
  std::string tag() const;
};

/// Results shared by runs with the same content: the path check by `path_key` (robot,
/// trajectory, end time, cable model), the step check by `step_key` (the whole scenario).
/// Thread-safe.
class PreflightCache {
 public:
  bool find_path(const std::string& key, PathCheck& out) const;
  void put_path(const std::string& key, const PathCheck& v);
  bool find_step(const std::string& key, StepCheck& out) const;
  void put_step(const std::string& key, const StepCheck& v);

 private:
  mutable std::mutex mu_;
  std::map<std::string, PathCheck> path_;
  std::map<std::string, StepCheck> step_;
};

/// All checks of one run. With a cache and non-empty keys, shared results are reused.
Preflight preflight(const Scenario& sc, PreflightCache* cache = nullptr,
                    const std::string& path_key = "", const std::string& step_key = "");

}  // namespace cdpr
