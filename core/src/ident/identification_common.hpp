// Internal helpers shared by the identification sources (not installed).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "cdpr/ident/identification.hpp"

namespace cdpr::detail {

using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;

std::unique_ptr<ceres::LossFunction> make_loss(RobustLoss loss, double scale);

/// SVD analysis of a Jacobian in reported coordinates (columns normalised first): rank,
/// condition number and the names of the parameters in the (near) null space.
Identifiability analyse_jacobian(const MatX& J, const std::vector<std::string>& names,
                                 double rank_tolerance);

/// Pseudo-inverse of J^T J (reported coordinates) restricted to the column-space; used when
/// ceres::Covariance refuses a rank-deficient problem.
MatX pseudo_inverse_covariance(const MatX& J, double rank_tolerance);

/// Ceres covariance of the given (non-constant) blocks, tangent coordinates, stacked in order.
/// Returns false if Ceres cannot compute it.
bool ceres_covariance(ceres::Problem& problem, const std::vector<const double*>& blocks,
                      const std::vector<int>& tangent_sizes, int num_threads, bool dense,
                      MatX& cov);

/// Fills estimates from values, covariance (reported coordinates) and identifiability.
void fill_estimates(IdResult& r, const std::vector<std::string>& names, const VecX& values,
                    const MatX& cov);

/// Solves `problem` with the tolerances both fits use (tight: the fits reach rounding level on
/// noise-free data) and fills the Summary-derived fields of an IdResult.
IdResult solve_and_summarise(ceres::Problem& problem, ceres::LinearSolverType solver,
                             int num_threads, int max_iterations, long num_samples,
                             long num_residuals);

/// While alive, Ceres' glog messages (from any thread) are collected here instead of stderr.
class SolverLogCapture {
 public:
  SolverLogCapture();
  ~SolverLogCapture();
  SolverLogCapture(const SolverLogCapture&) = delete;
  SolverLogCapture& operator=(const SolverLogCapture&) = delete;
  std::vector<std::string> take();
  void add(std::string line);

 private:
  std::mutex mu_;
  std::vector<std::string> lines_;
};

/// Sets r.success and r.failure_reason from the checks of "Honest status" (identification.hpp).
/// residual_problem: empty, or why the residuals are too large.
void set_status(IdResult& r, bool finite, bool covariance_failed,
                const std::string& residual_problem);

double seconds_since(const std::chrono::steady_clock::time_point& t0);

}  // namespace cdpr::detail
