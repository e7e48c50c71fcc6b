// A simulation scenario (cdpr/sim/scenario.hpp) from JSON: robot, controller (and its model),
// trajectory, plant and simulator options. This is the unit the study runner sweeps over. Schema
// (all optional except "robot"; unknown fields are errors):
// {
//   "name": text, "description": text, "rules": {...},  // free comments, not read
//                                 // ("rules": the rule behind each number, cdpr setup)
//   "robot": "kntu_cdrpm.json" | {robot object},          // path relative to the file
//   "controller": {"type": "integrated", "Kpw": 1e4, "Kvw": 1e3, "Kpj": 2e5, "Kvj": 2e4,
//                  "tension_distribution": "exact", "tension_guard": "none",
//                  "tension_rate_limit_N": 50,  // "rate_limited" only, > 0
//                  "coriolis_feedforward": false,
//                  "gain_scale": 1 | "auto", "gain_margin": 2,   // docs/MODEL.md §Stability
//                  "model": {"robot": path | object (default: the plant's robot),
//                            "mass_scale": 1, "inertia_scale": 1, "cable_density_scale": 1,
//                            "anchor_error_m": 0, "anchor_seed": 1,
//                            "identified": "estimates.json"}},  // optional: the robot with the
//                            // estimates of `cdpr identify` substituted (ident_json.hpp,
//                            // apply_identified, through identified_params_reader() below),
//                            // path relative to the file; scales apply on top
//   "trajectory": {"type": "helix", ...},                  // see trajectory.hpp
//   "plant": {"cable_model": "massless" | "inertial" | "inertial_with_weight",
//             "slack_cables": true,
//             "disturbance": {"type": "none" | "constant" | "sine" | "step" | "random",
//                             "amplitude": number or [6], "frequency_hz": 1, "start_s": 0,
//                             "bandwidth_hz": 5, "seed": 1}},
//   "simulator": {"dt_s": 5e-5, "t_end_s": (trajectory end + 0.5 s),  // if given, > 0
//                 "control": {"mode": "continuous" | "sampled",
//                             "rate_hz": 1000 | "continuous",  // a rate alone: sampled
//                             "delay_samples": 0,              // measurement delay (samples)
//                             "noise_length_m": 0, "noise_position_m": 0,
//                             "noise_rotation_rad": 0, "encoder_resolution_m": 0, "seed": 1,
//                             // docs/MODEL.md §State estimation; pose noise: true_pose only
//                             "estimator": "true_pose" | "forward_kinematics",
//                             "velocity_bandwidth_hz": 200,  // sampled: < rate_hz / 2
//                             "velocity_damping": 0.7071},
//                 "initial_offset": {"position_m": [0, 0, 0], "rotation_rad": [0, 0, 0]},
//                 "divergence": {"position_m": 0.05, "rotation_rad": 0.5},
//                 "log_rate_hz": 1000,              // 0: no log; else >= 0.001
//                 "linear_analysis": false}   // also the linearised spectral radius
// }
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "cdpr/model/robot_model.hpp"
#include "cdpr/sim/scenario.hpp"

namespace cdpr {

/// The "identified" step of controller.model: `base` with the estimates in the file at `path`
/// substituted; throws ConfigError naming `path`. The reader calls it through this function
/// object, not the identification code, so that scenario reading does not depend on cdpr/ident/;
/// the built-in one (io/ident_json.cpp) reads the estimates `cdpr identify` writes.
using IdentifiedParamsReader =
    std::function<RobotParams(const RobotParams& base, const std::string& path)>;
/// The reader scenario_from_json calls: the built-in one unless replaced.
const IdentifiedParamsReader& identified_params_reader();
/// Replaces it (another estimates format, a test double); an empty one restores the built-in.
/// Like a registry entry, set it before any thread reads a scenario.
void set_identified_params_reader(IdentifiedParamsReader reader);

namespace detail {
/// The built-in reader, defined in io/ident_json.cpp. The reader's reference to it also keeps
/// that file in a program linked from the static library.
IdentifiedParamsReader builtin_identified_params_reader();
}  // namespace detail

/// `source` names the document in errors; relative paths resolve against `base_dir`.
Scenario scenario_from_json(const nlohmann::json& j, const std::string& source,
                            const std::string& base_dir);
Scenario load_scenario(const std::string& path);

}  // namespace cdpr
