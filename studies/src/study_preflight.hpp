// Pre-flight checks of a study's runs (cdpr/sim/preflight.hpp): `cdpr check` prints them per
// run, `cdpr study` and `cdpr simulate` print the one-line summary first and record each run's
// verdict (runs.csv column `preflight`).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cdpr/sim/preflight.hpp"
#include "cdpr/studies/study.hpp"

namespace cdpr::study {

/// The cache keys of a run's scenario JSON: the path check depends on the robot, the
/// trajectory, the end time and the cable model; the step check on the whole scenario.
std::string preflight_path_key(const nlohmann::json& scenario);
std::string preflight_step_key(const nlohmann::json& scenario);

/// One run's verdict; `error` is set (and the checks empty) when the scenario does not load.
struct RunPreflight {
  Preflight checks;
  std::string error;
  bool clean() const { return error.empty() && checks.clean(); }
  std::string tag() const { return error.empty() ? checks.tag() : "error"; }
};

/// Above this many runs `cdpr study` skips the pre-flight (about 10 ms a run whose path or gains
/// differ from every other's) and runs.csv says "unchecked"; `cdpr check SPEC` still runs it.
inline constexpr std::size_t kMaxPreflightRuns = 20000;

/// Every run of `spec`, in parallel, sharing results between runs of equal content.
std::vector<RunPreflight> preflight_runs(const Spec& spec);

/// "pre-flight: 4 of 200 runs leave the feasible workspace, 2 use a step above RK4's stable
/// limit (see cdpr check)", or "pre-flight: all 200 runs clean".
std::string preflight_summary(const std::vector<RunPreflight>& runs);

}  // namespace cdpr::study
