// The four controllers of paper section III (docs/MODEL.md §Controllers):
//   joint-only      t = TD(G^) + t_j
//   workspace-only  t = TD(K_pw e + K_vw edot + G^)
//   IDC             t = TD(F_w + F_IDC),        F_w = K_pw e + K_vw edot, F_IDC = M^ xddot_d + G^
//   integrated      t = TD(F_w + F_IDC) + t_j
// with t_j = K_pj (L - L_d) + K_vj (Ldot - Ldot_d): a cable longer than desired pulls harder.
//
// A Controller owns its scratch, uses only its own (hatted) model, never allocates or throws in
// compute(), and is never shared between threads.
#pragma once

#include <string>

#include "cdpr/io/json_view.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/types.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "cdpr/trajectory/trajectory.hpp"

namespace cdpr {

enum class ControllerType { JointOnly, WorkspaceOnly, IDC, Integrated };
enum class TensionGuard { None, NullSpaceShift };

const char* to_string(ControllerType type);
bool parse_controller_type(const std::string& name, ControllerType& out);  ///< "joint", ...
const char* to_string(TensionGuard guard);

struct ControllerConfig {
  ControllerType type = ControllerType::Integrated;
  Vec6 Kpw = Vec6::Constant(1e4);  ///< workspace stiffness (diagonal), N/m and N m/rad
  Vec6 Kvw = Vec6::Constant(1e3);  ///< workspace damping (diagonal)
  double Kpj = 2e5;                ///< joint stiffness, N/m, the same for every cable
  double Kvj = 2e4;                ///< joint damping, N s/m
  TdMethod td = TdMethod::ExactPolygon;
  TensionGuard guard = TensionGuard::None;
  /// Adds H^(x_d, xdot_d) = w_d x I^ w_d to F_IDC. Off in the paper; it matters only for an
  /// anisotropic inertia or an offset centre of mass.
  bool coriolis_feedforward = false;

  /// True if usable; otherwise `why` says which field is wrong.
  bool validate(std::string* why) const;
};

/// From {"type": "integrated", "Kpw": 1e4 or [6], "Kvw": ..., "Kpj": 2e5, "Kvj": 2e4,
///  "tension_distribution": "exact", "tension_guard": "none"|"null_space_shift",
///  "coriolis_feedforward": false}. Fields not listed in `extra_keys` or above are errors.
ControllerConfig controller_config_from_json(const JsonView& v,
                                             const std::vector<std::string>& extra_keys = {});

/// What the controller measures. Joint-only uses only L and Ldot (and the reference).
struct Measurement {
  Pose pose;
  Vec6 twist = Vec6::Zero();
  VecM L;     ///< m, measured cable lengths
  VecM Ldot;  ///< m, measured cable rates
};

/// Tolerance for "below t_min" / "above t_max" in flags and metrics (N).
inline constexpr double kTensionTolerance_N = 1e-6;

/// Bit flags in ControlOutput::flags.
enum ControlFlag : unsigned {
  kTdInfeasible = 1u << 0,     ///< the requested wrench is outside the feasible set
  kTdDegenerate = 1u << 1,     ///< W rank-deficient or input not finite
  kBelowMin = 1u << 2,         ///< some output tension < t_min (after t_j, before/without guard)
  kAboveMax = 1u << 3,         ///< some output tension > t_max
  kGuardInfeasible = 1u << 4,  ///< the guard could not restore the bounds
};

struct ControlOutput {
  VecM tensions_N;      ///< m, the command
  Vec6 wrench_request;  ///< F passed to TD (N, N m)
  TdResult td;          ///< result of the tension distribution
  unsigned flags = 0;   ///< ControlFlag bits
};

class Controller {
 public:
  /// `model` is the controller's own model (may differ from the plant's); it must outlive this.
  Controller(const RobotModel& model, const ControllerConfig& config);

  /// One control step. No allocation, no throw; problems are flags in the output.
  const ControlOutput& compute(const Measurement& y, const Reference& ref);

  const ControllerConfig& config() const { return config_; }
  const RobotModel& model() const { return *model_; }
  /// Cable lengths and Jacobian at the last desired pose (from the controller's model).
  const KinematicsData& desired_kinematics() const { return kin_d_; }

 private:
  const RobotModel* model_;
  ControllerConfig config_;
  KinematicsData kin_d_;  ///< at the reference pose
  KinematicsData kin_x_;  ///< at the measured pose
  ControlOutput out_;
};

}  // namespace cdpr
