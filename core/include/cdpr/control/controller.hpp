// Controllers (docs/MODEL.md §Controllers). The four of paper section III are built-in entries
// of the controller registry, one file each in core/src/control/controllers/:
//   joint       t = TD(G^) + t_j
//   workspace   t = TD(K_pw e + K_vw edot + G^)
//   idc         t = TD(F_w + F_IDC),        F_w = K_pw e + K_vw edot, F_IDC = M^ xddot_d + G^
//   integrated  t = TD(F_w + F_IDC) + t_j   (paper eqs. 12-14)
// with t_j = K_pj (L - L_d) + K_vj (Ldot - Ldot_d): a cable longer than desired pulls harder.
//
// A Controller owns its scratch, uses only its own (hatted) model, never allocates or throws in
// compute(), and is never shared between threads. No JSON here: cdpr/io/controller_json.hpp
// reads a ControllerConfig from a scenario.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/types.hpp"
#include "cdpr/registry/registry.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "cdpr/trajectory/trajectory.hpp"

namespace cdpr {

/// docs/INPUT_LIMITS.md: a gain_scale read from a scenario lies in [kMinGainScale,
/// kMaxGainScale] (the "auto" rule and the stability scan may go below), a gain_margin in
/// [1, kMaxGainMargin].
inline constexpr double kMinGainScale = 1e-3;
inline constexpr double kMaxGainScale = 1e3;
inline constexpr double kMaxGainMargin = 100.0;

enum class TensionGuard { None, NullSpaceShift };
const char* to_string(TensionGuard guard);

/// What every controller is built from. The gains and the distribution are common to the
/// family (each controller uses the ones its law needs); `options` holds the values of the
/// controller's own options (its registry entry's schema). Each field but `options` and
/// `gain_scale_auto` is an option of controller_options(), which reads, checks and documents
/// it; the defaults here are the options' defaults.
struct ControllerConfig {
  std::string type = "integrated";             ///< a controller registry name
  Vec6 Kpw = Vec6::Constant(1e4);              ///< workspace stiffness (diagonal), N/m and N m/rad
  Vec6 Kvw = Vec6::Constant(1e3);              ///< workspace damping (diagonal)
  double Kpj = 2e5;                            ///< joint stiffness, N/m, the same for every cable
  double Kvj = 2e4;                            ///< joint damping, N s/m
  std::string tension_distribution = "exact";  ///< a tension-method registry name
  /// "rate_limited" distribution: the largest change of a cable's tension per call, N (> 0).
  double tension_rate_limit_N = 50.0;
  /// Elastic cables: 0, the joint loop takes the encoder length l for the cable length; > 0, it
  /// takes l (1 + t/EA) with EA this value and t the distributed tension.
  double stretch_compensation_EA_N = 0.0;
  TensionGuard guard = TensionGuard::None;
  /// Adds H^(x_d, xdot_d) = w_d x I^ w_d to F_IDC. Off in the paper; it matters only for an
  /// anisotropic inertia or an offset centre of mass.
  bool coriolis_feedforward = false;
  /// Adds the joint PD t_j after the distribution: any workspace law becomes the outer loop of
  /// the paper's cascade (idc with it is exactly "integrated"). Always on for joint and
  /// integrated.
  bool joint_loop = false;
  OptionValues options;  ///< the type's own options; empty: the entry's defaults
  /// Multiplies K_pw, K_vw, K_pj and K_vj when the controller is built (the gains above stay
  /// as configured). "auto" in a scenario sets gain_scale_auto: the simulator then picks the
  /// scale of docs/MODEL.md §Stability for the run's control rate, with gain margin gain_margin.
  double gain_scale = 1.0;
  bool gain_scale_auto = false;
  double gain_margin = 2.0;
  /// With gain_scale_auto: the rule's answer for this very scenario when it is already known
  /// (a study's pre-flight computed it), so that the run does not search again. NaN: search.
  double gain_scale_auto_known = std::numeric_limits<double>::quiet_NaN();

  /// True if usable; otherwise `why` says which field is wrong ("field: expected ..., got
  /// ..."). Checks every field by controller_options() and the options against the entry's
  /// schema.
  bool validate(std::string* why) const;
};

/// One common option of every controller, a field of ControllerConfig: the one place that names
/// it, documents it, converts it and checks it. Its default is the field's value in a default
/// ControllerConfig. The registry's common-option schema, the JSON reader and
/// ControllerConfig::validate are all made from controller_options().
struct ControllerOption {
  enum Flag : unsigned {
    kSelectsEntry = 1u << 0,  ///< "type": picks the registry entry, not one of its options
    kInLabel = 1u << 1,       ///< part of controller_label() (a study's controller column)
    kOrAuto = 1u << 2,        ///< a number, or the string "auto"
  };
  const char* name;  ///< the JSON field
  const char* doc;   ///< one line, for `cdpr list controllers`
  OptionValue (*get)(const ControllerConfig& c);
  void (*set)(ControllerConfig& c, const OptionValue& v);  ///< `v` has passed check()
  /// Empty if `v` is usable, else what was expected and what was got ("expected ..., got -1").
  std::string (*check)(const OptionValue& v);
  unsigned flags;

  /// The value in a default ControllerConfig; its kind is the option's kind.
  OptionValue default_value() const { return get(ControllerConfig{}); }
};
/// Every common option, in listing order ("type" first).
const std::vector<ControllerOption>& controller_options();
/// The option of that JSON name, or nullptr.
const ControllerOption* find_controller_option(const std::string& name);
/// How studies name a controller: its type, with "+joint_loop" for a law whose joint loop is
/// switched on (not for an entry that has it always, joint and integrated).
std::string controller_label(const ControllerConfig& c);

/// What the controller measures. Joint-only uses only L and Ldot (and the reference).
struct Measurement {
  Pose pose;
  Vec6 twist = Vec6::Zero();
  VecM L;     ///< m, measured cable lengths
  VecM Ldot;  ///< m, measured cable rates
  /// Optional: inverse_kinematics(*kinematics_model, pose) done by the caller. A controller
  /// whose model is that very object uses them instead of its own (the simulator shares the
  /// plant's this way); nullptr: none.
  const KinematicsData* kinematics = nullptr;
  const RobotModel* kinematics_model = nullptr;
};

/// Tolerance for "below t_min" / "above t_max" in flags and metrics (N).
inline constexpr double kTensionTolerance_N = 1e-6;

/// Bit flags in ControlOutput::flags (they are logged per sample, so a bit set is kept).
enum ControlFlag : unsigned {
  kTdInfeasible = 1u << 0,     ///< the requested wrench is outside the feasible set
  kTdDegenerate = 1u << 1,     ///< W rank-deficient or input not finite
  kBelowMin = 1u << 2,         ///< some output tension < t_min (after t_j, before/without guard)
  kAboveMax = 1u << 3,         ///< some output tension > t_max
  kGuardInfeasible = 1u << 4,  ///< the guard could not restore the bounds
};

struct ControlOutput {
  VecM tensions_N;      ///< m, the command
  VecM td_tensions_N;   ///< m, what TD returned (before t_j and the guard): internal-force metric
  Vec6 wrench_request;  ///< F passed to TD (N, N m)
  TdResult td;          ///< result of the tension distribution
  unsigned flags = 0;   ///< ControlFlag bits
};

/// Base of every controller: the law is compute(); the protected members are the building
/// blocks the laws share, so a new controller composes them instead of copying them.
class Controller {
 public:
  virtual ~Controller() = default;
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// One control step. No allocation, no throw; problems are flags in the output.
  virtual const ControlOutput& compute(const Measurement& y, const Reference& ref) = 0;
  /// Clears any internal state (integrators, filters) before a new run.
  /// Overrides must call Controller::reset() (it clears the tension-distribution workspace and
  /// the clock of advance_clock()).
  /// The distribution calls whose tension_rate_limit_N was dropped ("rate_limited": no
  /// distribution within the limit existed), over the controller's life.
  long tension_rate_limit_drops() const { return td_ws_.rate_limit_dropped; }
  virtual void reset() {
    td_ws_.clear();
    t_prev_s_ = -1.0;
  }
  /// Whether the law's discrete-time parts (observers) are stable when it is called every
  /// `period_s` seconds; otherwise false and `why` names the option and the poles. The
  /// simulator asks before a run (the control period, or the RK4 half step in continuous
  /// control). Static laws: always true.
  virtual bool check_period(double period_s, std::string* why) const {
    (void)period_s;
    (void)why;
    return true;
  }
  /// The law's own states (integrator, observer, parameter estimates; each controller's file
  /// says the layout), for logs and tests. Empty for a static law.
  const Eigen::VectorXd& internal_state() const { return state_; }

  /// The whole-loop stability analysis (docs/MODEL.md §Whole-loop stability) linearises the
  /// sampled loop by central differences of one control period about a frozen operating point,
  /// so it must be able to set every number that compute() carries from one call to the next.
  /// A law says how through this interface:
  ///   Stateless   compute() is a function of (y, ref) alone;
  ///   Exposed     its states are the loop_state_size() numbers of save/load_loop_state();
  ///   Undeclared  unknown (the default, e.g. a user's law that predates the interface): the
  ///               analysis treats it as stateless and warns that it does.
  /// The analysis calls reset(), then load_loop_state(), then set_clock(t - T), then compute()
  /// at t: the law integrates its states over T as in a run.
  enum class StateInterface { Undeclared, Stateless, Exposed };
  virtual StateInterface state_interface() const { return StateInterface::Undeclared; }
  virtual int loop_state_size() const { return 0; }
  /// Writes the loop_state_size() numbers (all that a later compute() reads of earlier calls).
  virtual void save_loop_state(double* out) const { (void)out; }
  /// Sets them, and marks the law as past its first call (no initialisation on the next one).
  virtual void load_loop_state(const double* in) { (void)in; }
  /// What the analysis assumes of states the law does not expose (e.g. "parameter estimates
  /// frozen"), or nullptr.
  virtual const char* loop_state_assumption() const { return nullptr; }
  /// The clock of advance_clock(): the next call at ref.t_s > t_prev_s integrates its states over
  /// ref.t_s - t_prev_s.
  void set_clock(double t_prev_s) { t_prev_s_ = t_prev_s; }

  const ControllerConfig& config() const { return config_; }
  const RobotModel& model() const { return *model_; }
  /// Cable lengths and Jacobian at the last desired pose (from the controller's model).
  const KinematicsData& desired_kinematics() const { return kin_d_; }

 protected:
  /// `model` is the controller's own model (may differ from the plant's); it must outlive this.
  /// Throws ConfigError if the configuration is invalid.
  Controller(const RobotModel& model, const ControllerConfig& config);

  /// Inverse kinematics at the reference and, if `uses_pose`, at the measured pose; W at the
  /// measured pose (or at the desired one for a controller that measures no pose). Clears the
  /// flags.
  void begin_step(const Measurement& y, const Reference& ref, bool uses_pose);
  /// G^ at the measured (or desired) orientation.
  Vec6 gravity_wrench(const Measurement& y, const Reference& ref, bool uses_pose) const;
  /// F += K_pw e + K_vw edot (the workspace PD, F_w of paper eq. 12).
  void add_workspace_pd(const Measurement& y, const Reference& ref, Vec6& F) const;
  /// The same with e = pose_error(x_d, x) and edot = xdot_d - xdot already at hand.
  void add_workspace_pd(const Vec6& e, const Vec6& edot, Vec6& F) const {
    F += config_.Kpw.cwiseProduct(e) + config_.Kvw.cwiseProduct(edot);
  }
  /// F += M^ xddot_d (+ the Coriolis feedforward if configured): F_IDC - G^ of paper eq. 13.
  void add_idc_feedforward(const Measurement& y, const Reference& ref, Vec6& F) const;
  /// t = TD(F) with the configured method, at the W of begin_step.
  void distribute(const Vec6& F);
  /// t += t_j (paper eq. 14's joint term), then the tension guard if configured.
  void add_joint_pd(const Measurement& y, const Reference& ref);
  /// Sets the bound flags and returns the output.
  const ControlOutput& finish();
  /// The time since the previous call at a later reference time (s), 0 at the first call and
  /// whenever ref.t_s has not advanced (RK4 stages 2 and 3 share a time; the stability analysis
  /// calls at a frozen time). Stateful laws integrate their states over it, so that they are
  /// digital controllers at the control period in sampled control, and are updated at the
  /// stage times (forward Euler) in continuous control.
  double advance_clock(const Reference& ref) {
    const double dt = t_prev_s_ >= 0.0 && ref.t_s > t_prev_s_ ? ref.t_s - t_prev_s_ : 0.0;
    if (t_prev_s_ < 0.0 || ref.t_s > t_prev_s_) t_prev_s_ = ref.t_s;
    return dt;
  }

  const RobotModel* model_;
  ControllerConfig config_;
  TdSolveFn td_;          ///< the configured tension distribution
  TdSolveWsFn td_ws_fn_;  ///< the same with a workspace, or null if the method has none
  /// Null space of W_ shared by distribute() and the guard, and the polygon's warm start.
  TdWorkspace td_ws_;
  KinematicsData kin_d_;  ///< at the reference pose
  VecM Ldot_d_;           ///< J(x_d) xdot_d, the joint PD's reference rates
  KinematicsData kin_x_;  ///< at the measured pose
  Pose kin_d_pose_;       ///< the pose kin_d_ holds (valid once kin_d_valid_)
  bool kin_d_valid_ = false;
  Mat6M W_;  ///< structure matrix of the current step
  ControlOutput out_;
  Eigen::VectorXd state_;   ///< internal_state(): sized by a stateful law's constructor
  double t_prev_s_ = -1.0;  ///< advance_clock(): the last reference time, < 0 before the first
};

/// Controller registry entry: makes a controller from its model and configuration.
struct ControllerEntry : EntryInfo {
  std::unique_ptr<Controller> (*make)(const RobotModel& model,
                                      const ControllerConfig& config) = nullptr;
  /// Optional: checks the values of the entry's own options (all present, defaults filled in);
  /// false and `why` ("option: expected ...") if one is unusable. Run by
  /// ControllerConfig::validate, so a scenario file's error names the file.
  bool (*check_options)(const OptionValues& options, std::string* why) = nullptr;
  /// The law always adds the joint PD t_j (joint, integrated): the joint_loop option changes
  /// nothing, and controller_label() leaves it out.
  bool always_joint_loop = false;
};
using ControllerRegistry = Registry<ControllerEntry>;

/// The usual ControllerEntry::make: `T(model, config)`.
template <class T>
std::unique_ptr<Controller> make_controller_of(const RobotModel& model,
                                               const ControllerConfig& config) {
  return std::make_unique<T>(model, config);
}
/// The registry (built-ins registered on first use). Its common options are
/// controller_options() but "type".
ControllerRegistry& controller_registry();

/// Builds the controller config.type names. Throws ConfigError (unknown type, bad options).
std::unique_ptr<Controller> make_controller(const RobotModel& model,
                                            const ControllerConfig& config);

}  // namespace cdpr
