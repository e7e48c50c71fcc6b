// Forward kinematics: the platform pose from the m measured cable lengths.
//
// With m > 6 cables the lengths over-determine the pose, so FK is a nonlinear least-squares
// problem  min_x  sum_i (L_i(x) - L_i^measured)^2  over x = (p, R). A zero minimum means the
// lengths are consistent; a clearly non-zero one means no pose produces them (a cable slipped, an
// encoder is off, the model is wrong), and that is reported as a status, never as a pose.
//
// Two solvers with the same inputs and result type:
//  - forward_kinematics: Ceres, automatic differentiation, the rotation as a unit quaternion on
//    ceres::EigenQuaternionManifold. The reference solver.
//  - forward_kinematics_lm: Levenberg-Marquardt in plain Eigen with the analytic Jacobian of
//    kinematics.hpp and the exact Hessian, no heap allocation. For the inner loop (state
//    estimation at every step).
// Gauss-Newton (Ceres) converges only linearly at the non-zero minimum of inconsistent lengths
// (a 5 cm error on one cable takes ~50 iterations); when the iteration limit stops it there, one
// exact-Hessian Newton step certifies the minimum, so the status is Inconsistent, not
// NoConvergence.
#pragma once

#include <string>

#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/types.hpp"

namespace cdpr {

struct FkOptions {
  /// Upper bound on solver iterations (successful plus unsuccessful steps).
  int max_iterations = 50;
  /// Stop when the relative decrease of the cost in one step is below this.
  double function_tolerance = 1e-14;
  /// Stop when the step is below parameter_tolerance * (|x| + parameter_tolerance).
  double parameter_tolerance = 1e-14;
  /// Above this RMS length residual (m) at the solution the lengths are declared inconsistent:
  /// no pose of this robot produces them (or the guess led to a spurious local minimum).
  double residual_tolerance_m = 1e-7;

  /// True if every field is usable; otherwise false and, if `why` is non-null, the reason.
  bool Validate(std::string* why) const;
};

enum class FkStatus {
  Converged,      ///< the pose reproduces the lengths to within residual_tolerance_m (RMS)
  Inconsistent,   ///< the solver stopped at a minimum whose RMS residual is above the tolerance
  NoConvergence,  ///< iteration limit or numerical failure before any stopping test held
  InvalidInput,   ///< wrong number of lengths, non-finite or non-positive length, bad guess or
                  ///< invalid options; nothing was solved
};

struct FkResult {
  FkStatus status = FkStatus::InvalidInput;
  /// The solver's final pose. Only meaningful if status == Converged; for Inconsistent it is the
  /// least-squares best fit, for InvalidInput it is the guess.
  Pose pose;
  /// sqrt(sum_i (L_i(pose) - L_i)^2 / m) at `pose` (m); NaN for InvalidInput.
  double rms_residual_m = 0.0;
  int iterations = 0;
  double time_us = 0.0;  ///< wall-clock time of the whole call
};

/// Solves the pose from the m cable lengths `lengths_m` (m entries, metres), starting at `guess`,
/// with Ceres: autodiff residuals L_i(x) - L_i, the rotation as an Eigen-ordered quaternion on
/// ceres::EigenQuaternionManifold, dense QR, single-threaded and silent. Never throws.
FkResult forward_kinematics(const RobotModel& robot, const VecM& lengths_m, const Pose& guess,
                            const FkOptions& options = {});

/// The same problem solved by Levenberg-Marquardt in plain Eigen: the Jacobian rows of
/// inverse_kinematics are exactly dL/d[translation; world rotation vector], and the update is
/// p += dp, R = exp(dphi) R. The model matrix is the exact Hessian J^T J + sum_i r_i Hess(L_i)
/// while the residual is above tolerance (quadratic convergence also for inconsistent lengths),
/// Gauss-Newton J^T J otherwise. Fixed-size matrices only: no heap allocation. Never throws.
FkResult forward_kinematics_lm(const RobotModel& robot, const VecM& lengths_m, const Pose& guess,
                               const FkOptions& options = {});

const char* to_string(FkStatus status);

}  // namespace cdpr
