// Linearised stability of a scenario's closed loop (docs/MODEL.md §Stability).
//
// Sampled control: the zero-order-hold loop over one control period T, linearised about a
// frozen reference (a pose of the path held still, twist and acceleration zero). The state of
// the one-period map is the whole loop's (docs/MODEL.md §Whole-loop stability): the pose error
// and twist (12 numbers: dp, dphi, v, w in the world frame), the drums and the stretch of
// elastic cables, the pose estimator's warm start and velocity filter, the d pending samples of
// a measurement delay and the controller's own states (Controller::state_interface). Its
// Jacobian is taken by central differences of the simulator's own period (the same SimRun code:
// plant, drives, RK4 sub-steps h = T/k, estimator, delay line, controller), so the linear
// verdict and the simulation describe the same discrete system. The loop is stable when the
// spectral radius is below 1 at every frozen pose.
//
// Continuous control: the eigenvalues of the closed loop's Jacobian (controller evaluated at the
// state), and from them the largest RK4 step h with |R(h lambda)| <= 1 for every eigenvalue,
// R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "cdpr/sim/scenario.hpp"

namespace cdpr {

struct StabilityOptions {
  int poses = 9;             ///< frozen poses at t_k = k t_end / (poses - 1), k = 0..poses-1
  double rel_tol = 0.01;     ///< bisection tolerance on the rate (and on the gain scale)
  double rate_min_hz = 1.0;  ///< bracket of the search for the lowest stable rate
  double rate_max_hz = 1e6;  ///< where the search starts (must be stable there)
  double fd_step = 1e-7;     ///< central-difference step on each state coordinate (m, rad, /s)
  double gain_scale = 1.0;   ///< multiplies the scenario's gain scale
  int delay_samples = -1;    ///< < 0: the scenario's simulator.control.delay_samples
  /// true: the whole loop (docs/MODEL.md §Whole-loop stability): plant, drums and elastic
  /// cables, the estimator, the delay line of measurements and the controller's states.
  /// false: the plant and a stateless controller only (12 coordinates and d delayed states,
  /// the analysis of releases before the whole-loop one), for comparison.
  bool whole_loop = true;
};

/// The dominant mode of a one-period map (the eigenvalue of largest modulus).
struct Mode {
  std::complex<double> z{0.0, 0.0};  ///< eigenvalue of the one-period map
  double frequency_hz = 0.0;         ///< |arg z| / (2 pi T)
  int dof = 0;                       ///< 0..5: x, y, z, theta_x, theta_y, theta_z
};
/// "x", "y", "z", "theta_x", "theta_y", "theta_z".
const char* dof_name(int dof);

/// One frozen pose of the path: where the loop is linearised.
struct FrozenPose {
  double t_s = 0.0;
  Pose pose;
};
/// The frozen poses along the scenario's trajectory (evenly in time over [0, end]).
std::vector<FrozenPose> frozen_poses(const Scenario& sc, int count);

struct SampledAnalysis {
  double rate_hz = 0.0;
  double period_s = 0.0;
  int substeps = 1;              ///< plant steps per period, k = ceil(T / h_max)
  double spectral_radius = 0.0;  ///< worst over the frozen poses
  int worst_pose = 0;            ///< index into the frozen poses
  double worst_t_s = 0.0;        ///< its time on the path
  Mode dominant;                 ///< at the worst pose
  int states = 0;                ///< size of the one-period map's state
  /// Non-empty: why the linearisation cannot be trusted here (spectral_radius is then NaN):
  /// a catenary plant, a distribution that carries state or whose active set changes at the
  /// operating point, quantisation large against the motion, slack cables at the operating point.
  std::string untrusted;
  /// What the verdict assumes: a controller analysed as stateless because it does not declare
  /// its states (Controller::state_interface), frozen adaptive parameters.
  std::vector<std::string> notes;
};

/// The sampled loop at `rate_hz` (h_max = the scenario's simulator.dt_s). Throws ConfigError
/// on a bad rate or scenario.
SampledAnalysis analyse_sampled(const Scenario& sc, double rate_hz,
                                const StabilityOptions& opt = {});

struct ContinuousAnalysis {
  std::vector<std::complex<double>> eigenvalues;  ///< at the worst pose (1/s)
  double max_real_part = 0.0;                     ///< worst over the poses (1/s); < 0: stable
  double rk4_max_step_s = 0.0;  ///< largest stable RK4 step, worst over the poses (0: unstable)
  int worst_pose = 0;           ///< the pose that limits the RK4 step
};
ContinuousAnalysis analyse_continuous(const Scenario& sc, const StabilityOptions& opt = {});

/// Largest h with |R(h lambda)| <= 1 on (0, h] for RK4 (infinity for lambda = 0, 0 if
/// Re lambda > 0). On the real axis 2.7853/|lambda|, on the imaginary axis 2 sqrt(2)/|lambda|.
double rk4_max_stable_step(std::complex<double> lambda);

struct RateBoundary {
  bool found = false;               ///< false: stable at rate_min_hz, or unstable at rate_max_hz
  bool stable_at_max = true;        ///< false: no rate in the bracket is stable
  double min_stable_rate_hz = 0.0;  ///< the lowest stable rate, to rel_tol
  SampledAnalysis above;            ///< at min_stable_rate_hz
  SampledAnalysis below;            ///< at the highest rate found unstable
  int evaluations = 0;              ///< one-period Jacobians computed
  std::string untrusted;            ///< as SampledAnalysis::untrusted (then nothing was found)
};
/// The lowest stable ZOH rate: a scan of 8 rates per decade from rate_max_hz down to the first
/// unstable one, then that bracket narrowed to rel_tol on log rate (line estimates from the
/// unstable side with a probe across each, else bisection).
RateBoundary min_stable_rate(const Scenario& sc, const StabilityOptions& opt = {});

/// One block of the whole loop's state (docs/MODEL.md §Whole-loop stability): "plant" (dp, dphi,
/// v, w), "drums" (l, ldot per cable), "stretch tensions" (the last applied, N), "estimator" (the
/// last estimate as dp, dphi; the velocity filter's du_{k-1}, y_{k-1}, y_{k-2}), "pending
/// sample j" (pose, twist, L, Ldot; j = 1 the newest) and "controller" (its exposed states).
struct LoopBlock {
  std::string name;
  int offset = 0;
  int size = 0;
};

/// The whole sampled loop's one-period map linearised at one frozen pose, for a user's own
/// analysis: z_{k+1} - z0 = A (z_k - z0) to first order.
struct LoopLinearisation {
  Eigen::MatrixXd A;
  Eigen::VectorXd z0;             ///< the operating point, in the blocks' coordinates
  std::vector<LoopBlock> blocks;  ///< the layout of z
  double spectral_radius = 0.0;
  /// The distribution's active set switches at the operating point: A is the worst piece's.
  bool switching = false;
  std::string untrusted;  ///< non-empty: A is not meaningful (see SampledAnalysis::untrusted)
};
/// At `rate_hz`, the gains and delay of `sc` and `opt` (opt.whole_loop is ignored: always the
/// whole loop). Throws ConfigError on a bad scenario or rate.
LoopLinearisation linearise_loop(const Scenario& sc, double rate_hz, const FrozenPose& pose,
                                 const StabilityOptions& opt = {});
/// The nonlinear loop itself, frozen at `pose`: `periods` control periods of the simulator's own
/// steps from the loop state z (LoopLinearisation's coordinates), the state after each. Shorter
/// if the run diverges.
std::vector<Eigen::VectorXd> loop_periods(const Scenario& sc, double rate_hz,
                                          const FrozenPose& pose, const Eigen::VectorXd& z,
                                          int periods, const StabilityOptions& opt = {});

/// Where the sampled loop's spectral radius crosses 1 as every gain is scaled by s.
struct GainBoundary {
  bool found = false;  ///< false: stable at s_max, or unstable down to 2^-40 s_max
  bool stable_at_max = false;
  double stable_scale = 0.0;    ///< the largest scale found stable (to rel_tol)
  double unstable_scale = 0.0;  ///< the smallest scale found unstable
  int evaluations = 0;
};
/// The boundary scale s* below `s_max` (relative to the scenario's gain scale) on log s: steps
/// down by a factor 2 to 16 (extrapolating the last two unstable points) to a bracket, then line
/// estimates from the unstable side with a probe across each, else bisection, to rel_tol.
/// Throws ConfigError if the linearisation cannot be trusted.
GainBoundary boundary_gain_scale(const Scenario& sc, double rate_hz, double s_max,
                                 const StabilityOptions& opt = {});

/// What a linear analysis of this scenario's loop assumes whatever the pose: a controller that
/// does not declare its states, frozen adaptive parameters (SampledAnalysis::notes).
std::vector<std::string> linearisation_notes(const Scenario& sc);

/// The whole loop's state size (12 + drums + stretch + estimator + delay (12 + 2m) + the
/// controller's exposed states), for work estimates before any analysis.
double loop_state_size_bound(const Scenario& sc, int delay_samples);

/// The largest worst-case cost of the gain_scale "auto" search, in RK4 steps (about 10 s):
/// evaluations x poses x 24 (1 + delay) x ceil(period / dt_s) (docs/INPUT_LIMITS.md).
inline constexpr double kMaxAutoGainSteps = 1e7;

/// The gain rule of docs/MODEL.md §Stability: s = min(1, s* / margin), s* the gain scale at
/// which the sampled loop at `rate_hz` reaches spectral radius 1 (a gain margin of `margin`,
/// 2 = 6 dB). Every gain of the controller (K_pw, K_vw, K_pj, K_vj) is scaled together, so
/// the paper's ratios are kept. Throws ConfigError if the loop is unstable at every scale, or if
/// its linearisation cannot be trusted (SampledAnalysis::untrusted): "auto" is then refused with
/// the reason.
double auto_gain_scale(const Scenario& sc, double rate_hz, double margin,
                       const StabilityOptions& opt = {});

}  // namespace cdpr
