#include "cdpr/kinematics/forward_kinematics.hpp"

#include <ceres/autodiff_cost_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "cdpr/kinematics/cable_length.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/kinematics/pulley.hpp"
#include "cdpr/model/so3.hpp"

namespace cdpr {

bool FkOptions::Validate(std::string* why) const {
  auto no = [why](const char* msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  if (max_iterations < 1) return no("max_iterations: expected at least 1");
  // The negated comparisons also reject NaN.
  if (!(function_tolerance >= 0.0) || !std::isfinite(function_tolerance))
    return no("function_tolerance: expected a finite number >= 0");
  if (!(parameter_tolerance >= 0.0) || !std::isfinite(parameter_tolerance))
    return no("parameter_tolerance: expected a finite number >= 0");
  if (!(residual_tolerance_m > 0.0) || !std::isfinite(residual_tolerance_m))
    return no("residual_tolerance_m: expected a finite number > 0");
  return true;
}

const char* to_string(FkStatus status) {
  switch (status) {
    case FkStatus::Converged:
      return "converged";
    case FkStatus::Inconsistent:
      return "inconsistent";
    case FkStatus::NoConvergence:
      return "no_convergence";
    case FkStatus::InvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;

double elapsed_us(Clock::time_point start) {
  return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
}

// A guess whose rotation is this far from orthonormal is a caller bug, not a starting point.
constexpr double kMaxGuessOrthonormalityError = 1e-6;

bool valid_input(const RobotModel& robot, const VecM& lengths_m, const Pose& guess,
                 const FkOptions& options) {
  if (!options.Validate(nullptr)) return false;
  if (lengths_m.size() != robot.num_cables()) return false;
  // A cable length is a distance: finite and strictly positive.
  if (!lengths_m.allFinite() || !(lengths_m.minCoeff() > 0.0)) return false;
  if (!guess.p_world.allFinite() || !guess.R_world_platform.allFinite()) return false;
  if (!(orthonormality_error(guess.R_world_platform) < kMaxGuessOrthonormalityError)) return false;
  return guess.R_world_platform.determinant() > 0.0;  // a reflection is no rotation
}

FkResult invalid_result(const Pose& guess, Clock::time_point start) {
  FkResult r;
  r.status = FkStatus::InvalidInput;
  r.pose = guess;
  r.rms_residual_m = std::numeric_limits<double>::quiet_NaN();
  r.iterations = 0;
  r.time_us = elapsed_us(start);
  return r;
}

// The status from the final residual and whether a stopping test (rather than the iteration
// limit or a failure) ended the solve. A residual within tolerance means the pose explains the
// measurements, whichever way the solver stopped; a residual above it at a genuine stationary
// point means no nearby pose does.
FkStatus classify(double rms_residual_m, bool stopped_by_tolerance, const FkOptions& options) {
  if (!std::isfinite(rms_residual_m)) return FkStatus::NoConvergence;
  if (rms_residual_m <= options.residual_tolerance_m) return FkStatus::Converged;
  return stopped_by_tolerance ? FkStatus::Inconsistent : FkStatus::NoConvergence;
}

double rms(const VecM& r) { return std::sqrt(r.squaredNorm() / static_cast<double>(r.size())); }

// Residuals r_i = |p + R(q) b_i - a_i| - L_i (paper eqs. 1-2) for all cables in one block, so
// Ceres evaluates one cost function of m residuals instead of m tiny ones.
struct CableLengthResiduals {
  const Mat3M* a;
  const Mat3M* b;
  const VecM* lengths_m;
  const RobotModel* robot;  // for the pulleys (docs/MODEL.md §Pulleys)

  template <typename T>
  bool operator()(const T* p, const T* q, T* residuals) const {
    const Vec3T<T> p_world(p[0], p[1], p[2]);
    // Eigen order (x, y, z, w), matching ceres::EigenQuaternionManifold. The manifold keeps q
    // unit, which Eigen's quaternion-vector product assumes.
    const Eigen::Map<const Eigen::Quaternion<T>> q_world_platform(q);
    for (int i = 0; i < lengths_m->size(); ++i) {
      const Vec3T<T> a_i = a->col(i).template cast<T>(), b_i = b->col(i).template cast<T>();
      if (robot->has_pulley(i)) {
        const Vec3T<T> B = p_world + q_world_platform * b_i;
        residuals[i] =
            pulley_geometry<T>(B, a->col(i), robot->pulley_axes().col(i), robot->pulley_radii()[i])
                .length -
            T((*lengths_m)[i]);
        continue;
      }
      residuals[i] = cable_length(p_world, q_world_platform, a_i, b_i) - T((*lengths_m)[i]);
    }
    return true;
  }
};

// The second-order part S = sum_i r_i Hess(L_i) of the Hessian J^T J + S of the cost
// f = |r|^2 / 2, in the coordinates of the update p' = p + dp, R' = exp(phi) R. With
// l = p + dp + exp(phi) E - a and exp(phi) E = E + phi x E + phi x (phi x E) / 2 + O(|phi|^3):
//   dl/d[dp; phi] = G = [I, -[E]x],
//   Hess(L) = G^T (I - s s^T) G / L + blockdiag(0, (s E^T + E s^T) / 2 - (s . E) I),
// the second term from s . (phi x (phi x E)) / 2 = ((s . phi)(E . phi) - |phi|^2 (s . E)) / 2.
// Gauss-Newton drops S. That is harmless when the residual vanishes at the solution but makes
// convergence linear, and slow, at the non-zero minimum of inconsistent lengths: a 5 cm error on
// one cable needs about 50 Gauss-Newton iterations, as the weakly determined rotation (0.1 m
// lever arms) has a curvature J^T J comparable to S.
// For a cable over a pulley (docs/MODEL.md §Pulleys) this is the straight cable's term with the
// wrapped length: an approximation (the gradient J^T r, and so the minimum, stay exact).
Mat6 second_order_term(const KinematicsData& kd, const VecM& r) {
  // Summed over cables with w_i = r_i / L_i, m_i = E_i x s_i (the moment row of J) and
  // K = [E]x, using K s = m, K K = E E^T - |E|^2 I and K^T = -K:
  //   top left     w (I - s s^T)
  //   top right    -w (K + s m^T)       (bottom left is its transpose)
  //   bottom right w (|E|^2 I - E E^T - m m^T) + r ((s E^T + E s^T) / 2 - (s . E) I)
  // Accumulating 3 x 3 sums keeps this at about 100 flops per cable.
  Mat3 w_ss = Mat3::Zero(), w_sm = Mat3::Zero(), w_EE_mm = Mat3::Zero(), r_sE = Mat3::Zero();
  Vec3 w_E = Vec3::Zero();
  double w_sum = 0.0, w_E2 = 0.0, r_sdotE = 0.0;
  for (int i = 0; i < r.size(); ++i) {
    const Vec3 s = kd.s.col(i);
    const Vec3 E = kd.E.col(i);
    const Vec3 m = kd.J.row(i).tail<3>().transpose();
    const double w = r[i] / kd.L[i];
    const Vec3 ws = w * s;
    w_ss.noalias() += ws * s.transpose();
    w_sm.noalias() += ws * m.transpose();
    w_EE_mm.noalias() += (w * E) * E.transpose() + (w * m) * m.transpose();
    r_sE.noalias() += (r[i] * s) * E.transpose();
    w_E += w * E;
    w_sum += w;
    w_E2 += w * E.squaredNorm();
    r_sdotE += r[i] * s.dot(E);
  }
  Mat6 S;
  S.topLeftCorner<3, 3>() = w_sum * Mat3::Identity() - w_ss;
  S.topRightCorner<3, 3>() = -(skew(w_E) + w_sm);
  S.bottomLeftCorner<3, 3>() = S.topRightCorner<3, 3>().transpose();
  S.bottomRightCorner<3, 3>() =
      (w_E2 - r_sdotE) * Mat3::Identity() - w_EE_mm + 0.5 * (r_sE + r_sE.transpose());
  return S;
}

// J^T J (6 x 6) for the m x 6 Jacobian. lazyProduct: with 6 + 6 + 8 >= 20 Eigen would otherwise
// route this dynamic-size product through its blocked GEMM kernel, which costs more than the
// product (it was 17 % of forward_kinematics_lm).
Mat6 gauss_newton_matrix(const KinematicsData& kd) { return kd.J.transpose().lazyProduct(kd.J); }

// A local certificate of inconsistency for a solve that ran out of iterations with a residual
// above the tolerance. At `pose` take one Newton step with the exact Hessian H = J^T J + S. If H
// is positive definite, the step is short compared with the platform's 0.1 m lever arms, and the
// cost actually reached agrees with the quadratic model's prediction f - g^T H^-1 g / 2, then
// the model describes the cost near its stationary point. If the model's minimum, less the
// model error just measured, is still above the tolerance, no pose nearby fits the lengths.
// The Newton point replaces `pose` when it is better (it is then closer to the best fit).
bool newton_certifies_inconsistent(const RobotModel& robot, const VecM& lengths_m, Pose& pose,
                                   double& rms_residual_m, const FkOptions& options) {
  constexpr double kTrustedStep = 1e-2;  // m and rad (rad x 0.1 m lever arm = 1 mm)
  const double m = static_cast<double>(lengths_m.size());
  KinematicsData kd(robot);
  inverse_kinematics(robot, pose, kd);
  const VecM r = kd.L - lengths_m;
  const Vec6 g = kd.J.transpose() * r;
  const Mat6 H = gauss_newton_matrix(kd) + second_order_term(kd, r);
  const Eigen::LLT<Mat6> llt(H);
  if (llt.info() != Eigen::Success) return false;
  const Vec6 delta = llt.solve(-g);
  if (!(delta.norm() < kTrustedStep)) return false;

  Pose newton;
  newton.p_world = pose.p_world + delta.head<3>();
  newton.R_world_platform = exp_so3(delta.tail<3>()) * pose.R_world_platform;
  inverse_kinematics(robot, newton, kd);
  const VecM r_newton = kd.L - lengths_m;
  const double f = 0.5 * r.squaredNorm();
  const double f_model = f + 0.5 * g.dot(delta);  // the model's minimum
  const double f_newton = 0.5 * r_newton.squaredNorm();
  if (!std::isfinite(f_newton)) return false;
  if (f_newton < f) {
    pose = newton;
    rms_residual_m = std::sqrt(2.0 * f_newton / m);
  }
  const double f_tolerance = 0.5 * m * options.residual_tolerance_m * options.residual_tolerance_m;
  return f_model - std::abs(f_newton - f_model) > f_tolerance;
}

}  // namespace

FkResult forward_kinematics(const RobotModel& robot, const VecM& lengths_m, const Pose& guess,
                            const FkOptions& options) {
  const auto start = Clock::now();
  if (!valid_input(robot, lengths_m, guess, options)) return invalid_result(guess, start);

  double p[3] = {guess.p_world.x(), guess.p_world.y(), guess.p_world.z()};
  const Quat q0 = Quat(guess.R_world_platform).normalized();
  double q[4] = {q0.x(), q0.y(), q0.z(), q0.w()};

  // Functor, cost function and manifold live on the stack; the problem only borrows them.
  CableLengthResiduals functor{&robot.frame_anchors(), &robot.platform_anchors(), &lengths_m,
                               &robot};
  ceres::AutoDiffCostFunction<CableLengthResiduals, ceres::DYNAMIC, 3, 4> cost(
      &functor, robot.num_cables(), ceres::DO_NOT_TAKE_OWNERSHIP);
  ceres::EigenQuaternionManifold quaternion_manifold;

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  problem.AddResidualBlock(&cost, nullptr, p, q);
  problem.SetManifold(q, &quaternion_manifold);

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  // Ceres' default gradient tolerance (1e-10) would stop a zero-residual solve with length
  // residuals near 1e-10 m, far from the 1e-12 m reachable; the parameter tolerance ends it
  // instead, once the steps reach round-off.
  so.gradient_tolerance = 1e-20;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;

  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  FkResult result;
  result.pose.p_world = Vec3(p[0], p[1], p[2]);
  result.pose.R_world_platform = Quat(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  KinematicsData kd(robot);
  inverse_kinematics(robot, result.pose, kd);
  result.rms_residual_m = rms(kd.L - lengths_m);
  // summary.iterations starts with iteration 0, the evaluation at the guess.
  result.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
  bool stopped_by_tolerance = summary.termination_type == ceres::CONVERGENCE;
  // Ceres' Gauss-Newton model converges only linearly at the non-zero minimum of inconsistent
  // lengths; when the iteration limit stops it there, certify the minimum from the exact Hessian.
  if (!stopped_by_tolerance && result.rms_residual_m > options.residual_tolerance_m)
    stopped_by_tolerance = newton_certifies_inconsistent(robot, lengths_m, result.pose,
                                                         result.rms_residual_m, options);
  result.status = classify(result.rms_residual_m, stopped_by_tolerance, options);
  result.time_us = elapsed_us(start);
  return result;
}

FkResult forward_kinematics_lm(const RobotModel& robot, const VecM& lengths_m, const Pose& guess,
                               const FkOptions& options) {
  const auto start = Clock::now();
  if (!valid_input(robot, lengths_m, guess, options)) return invalid_result(guess, start);

  // Levenberg-Marquardt (Madsen, Nielsen & Tingleff, "Methods for non-linear least squares
  // problems", 2004, algorithm 3.16) on x = (p, R) with the update p += dp, R = exp(dphi) R. The
  // rows of J are exactly dL/d[p; phi] for that world-frame update. The model matrix is the exact
  // Hessian H = J^T J + S (second_order_term), so convergence is quadratic also at the non-zero
  // minimum of inconsistent lengths; where H + mu D is not positive definite (far from a
  // minimum) the step falls back to Gauss-Newton, J^T J + mu D, which always is. Marquardt's
  // scaling D = diag(J^T J) makes the damping independent of the units (metres against radians).
  Pose x;
  x.p_world = guess.p_world;
  x.R_world_platform = Quat(guess.R_world_platform).normalized().toRotationMatrix();

  KinematicsData kd(robot);  // fixed capacity: no heap
  inverse_kinematics(robot, x, kd);
  VecM r = kd.L - lengths_m;
  double cost = 0.5 * r.squaredNorm();
  // S is dropped once the residual is within tolerance: there |S| / |J^T J| is about 1e-5 and
  // Gauss-Newton converges as fast, for less work.
  auto second_order = [&](const VecM& res) -> Mat6 {
    if (rms(res) > options.residual_tolerance_m) return second_order_term(kd, res);
    return Mat6::Zero();
  };
  Mat6 A = gauss_newton_matrix(kd);
  Mat6 S = second_order(r);
  Vec6 g = kd.J.transpose() * r;

  constexpr double kTau = 1e-4;  // initial damping relative to diag(A): near Newton
  double mu = kTau;
  double nu = 2.0;
  bool stopped_by_tolerance = false;
  int iterations = 0;
  while (iterations < options.max_iterations) {
    if (cost == 0.0) {  // exact fit: nothing left to decrease
      stopped_by_tolerance = true;
      break;
    }
    ++iterations;
    const Vec6 D = A.diagonal().cwiseMax(1e-12);  // guards a zero column (rank-deficient J)
    Mat6 M = A + S;
    M.diagonal() += mu * D;
    Eigen::LLT<Mat6> llt(M);
    if (llt.info() != Eigen::Success) {
      M = A;
      M.diagonal() += mu * D;
      llt.compute(M);
      if (llt.info() != Eigen::Success) break;  // NoConvergence (non-finite J)
    }
    const Vec6 delta = llt.solve(-g);

    const double x_norm = std::sqrt(x.p_world.squaredNorm() + 1.0);  // as Ceres: |p|, |q| = 1
    if (delta.norm() <= options.parameter_tolerance * (x_norm + options.parameter_tolerance)) {
      stopped_by_tolerance = true;
      break;
    }

    Pose x_new;
    x_new.p_world = x.p_world + delta.head<3>();
    x_new.R_world_platform = exp_so3(delta.tail<3>()) * x.R_world_platform;
    inverse_kinematics(robot, x_new, kd);
    const VecM r_new = kd.L - lengths_m;
    const double cost_new = 0.5 * r_new.squaredNorm();

    // Gain ratio: actual over predicted decrease. With M delta = -g the quadratic model
    // f + g.delta + delta.(M - mu D).delta / 2 decreases by delta.(mu D delta - g) / 2.
    const double predicted = 0.5 * delta.dot(mu * D.cwiseProduct(delta) - g);
    const double actual = cost - cost_new;
    const double rho = predicted > 0.0 ? actual / predicted : -1.0;
    if (rho > 0.0 && std::isfinite(cost_new)) {
      x = x_new;
      r = r_new;
      cost = cost_new;
      A = gauss_newton_matrix(kd);
      S = second_order(r);
      g.noalias() = kd.J.transpose() * r;
      const double c = 2.0 * rho - 1.0;
      mu *= std::max(1.0 / 3.0, 1.0 - c * c * c);
      nu = 2.0;
      if (actual <= options.function_tolerance * (cost + actual)) {  // relative to the old cost
        stopped_by_tolerance = true;
        break;
      }
    } else {
      mu *= nu;
      nu *= 2.0;
    }
  }
  FkResult result;
  result.pose = x;
  result.rms_residual_m = rms(r);
  if (!stopped_by_tolerance && result.rms_residual_m > options.residual_tolerance_m)
    stopped_by_tolerance = newton_certifies_inconsistent(robot, lengths_m, result.pose,
                                                         result.rms_residual_m, options);
  result.iterations = iterations;
  result.status = classify(result.rms_residual_m, stopped_by_tolerance, options);
  result.time_us = elapsed_us(start);
  return result;
}

}  // namespace cdpr
