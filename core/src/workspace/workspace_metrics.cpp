#include "cdpr/workspace/workspace_metrics.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// S W: moment rows divided by the characteristic length (docs/MODEL.md §Workspace metrics).
Mat6M scaled(const Mat6M& W, double L) {
  Mat6M s = W;
  s.bottomRows<3>() /= L;
  return s;
}

// y in R^k (k = rows + 1) orthogonal to the rows of the rows x k matrix M (the generalised
// cross product, y_j = (-1)^j det(M without column j)); zero if the rows are dependent.
using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, kMaxCables>;
void orthogonal_vector(const SmallMat& M, double* y) {
  const int rows = static_cast<int>(M.rows()), k = rows + 1;
  if (rows == 1) {
    y[0] = M(0, 1);
    y[1] = -M(0, 0);
    return;
  }
  if (rows == 2) {
    y[0] = M(0, 1) * M(1, 2) - M(0, 2) * M(1, 1);
    y[1] = M(0, 2) * M(1, 0) - M(0, 0) * M(1, 2);
    y[2] = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
    return;
  }
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> minor(rows, rows);
  for (int j = 0; j < k; ++j) {
    for (int c = 0, q = 0; c < k; ++c)
      if (c != j) minor.col(q++) = M.col(c);
    y[j] = ((j & 1) ? -1.0 : 1.0) * minor.determinant();
  }
}

}  // namespace

// Each facet normal n (scaled coordinates) has n^T S W = y^T with y_i = 0 on the 5 spanning
// columns; y lies in the row space, orthogonal to null(W) = span N, so on the other m - 5
// columns J it solves N_J^T y_J = 0 (m - 6 equations): a generalised cross product of the rows
// of N_J^T, and n = (S W W^T S)^{-1} S W y. Cost per subset O(m) instead of six 5 x 5
// determinants.
double capacity_margin(const Mat6M& W, const TensionBounds& bounds, const WrenchSet& required,
                       double characteristic_length_m, Vec6* normal) {
  const int m = static_cast<int>(W.cols());
  if (m < 7 || bounds.size() != m || !(characteristic_length_m > 0.0)) return -kInf;
  detail::WFactor f;
  if (!detail::factor_w(W, f, true) || f.r < 1) return -kInf;
  const Mat6M Ws = scaled(W, characteristic_length_m);
  Vec6 S;
  S << 1.0, 1.0, 1.0, 1.0 / characteristic_length_m, 1.0 / characteristic_length_m,
      1.0 / characteristic_length_m;
  const Eigen::LDLT<Mat6> gram(Ws * Ws.transpose());
  const Mat6M P = gram.solve(Ws);  // n = P y
  const VecM mid = 0.5 * (bounds.lo + bounds.hi), half_t = 0.5 * (bounds.hi - bounds.lo);
  const Vec6 w0 = S.cwiseProduct(required.nominal);
  const Vec6 r = S.cwiseProduct(required.half_range.cwiseAbs());
  const int nj = m - 5;
  double best = kInf;
  int in_subset[kMaxCables];
  int idx[5] = {0, 1, 2, 3, 4};
  SmallMat M(f.r, nj);
  double yj[kMaxCables];
  int J[kMaxCables];
  for (;;) {
    for (int i = 0; i < m; ++i) in_subset[i] = 0;
    for (int j = 0; j < 5; ++j) in_subset[idx[j]] = 1;
    for (int i = 0, q = 0; i < m; ++i)
      if (!in_subset[i]) J[q++] = i;
    for (int q = 0; q < nj; ++q) M.col(q) = f.N.row(J[q]).transpose();
    orthogonal_vector(M, yj);
    double y2 = 0.0;
    for (int q = 0; q < nj; ++q) y2 += yj[q] * yj[q];
    // N is orthonormal, so |y_J| is O(1) for independent spanning columns and 0 otherwise.
    if (y2 > 1e-20) {
      Vec6 n = Vec6::Zero();
      double h = 0.0, ymid = 0.0;
      for (int q = 0; q < nj; ++q) {
        n += P.col(J[q]) * yj[q];
        h += std::abs(yj[q]) * half_t[J[q]];
        ymid += yj[q] * mid[J[q]];
      }
      const double len = n.norm();
      // Support h about the centre (n . c = y . mid); the worst vertex of the required box is
      // |n . (w0 - c)| + sum_k |n_k| r_k from the centre.
      const double d = n.dot(w0) - ymid;
      const double s = (h - std::abs(d) - n.cwiseAbs().dot(r)) / len;
      if (s < best) {
        best = s;
        if (normal) *normal = (d >= 0.0 ? n : Vec6(-n)) / len;
      }
    }
    // Next 5-subset in lexicographic order.
    int j = 4;
    while (j >= 0 && idx[j] == m - 5 + j) --j;
    if (j < 0) break;
    ++idx[j];
    for (int k = j + 1; k < 5; ++k) idx[k] = idx[k - 1] + 1;
  }
  return best == kInf ? -kInf : best;
}

double tension_factor(const Mat6M& W) {
  const double sigma =
      tension_slack(W, Vec6::Zero(), TensionBounds::uniform(static_cast<int>(W.cols()), 0.0, 1.0));
  if (!(sigma > 1e-12)) return 0.0;
  return sigma / (1.0 - sigma);
}

double condition_number(const Mat6M& W, double characteristic_length_m) {
  if (!(characteristic_length_m > 0.0)) return kInf;
  const Mat6M Ws = scaled(W, characteristic_length_m);
  const Mat6 G = Ws * Ws.transpose();
  const Eigen::SelfAdjointEigenSolver<Mat6> es(G, Eigen::EigenvaluesOnly);
  const Vec6 ev = es.eigenvalues();  // ascending
  if (!(ev[0] > 1e-14 * ev[5])) return kInf;
  return std::sqrt(ev[5] / ev[0]);
}

InterferenceOptions workspace_interference_options(const RobotModel& robot) {
  return hull_interference_options(robot);
}

double characteristic_length(const RobotModel& robot, const MetricOptions& options) {
  return options.characteristic_length_m > 0.0 ? options.characteristic_length_m
                                               : robot.params().platform_half_size_m;
}

bool feasible_by_capacity(const RobotModel& robot, const Pose& pose,
                          const Vec6& disturbance_half_range, double characteristic_length_m,
                          KinematicsData& kd, double* margin) {
  inverse_kinematics(robot, pose, kd);
  const double s =
      capacity_margin(structure_matrix(kd), robot.tension_bounds(),
                      gravity_wrench_set(robot, pose.R_world_platform, disturbance_half_range),
                      characteristic_length_m);
  if (margin) *margin = s;
  return s >= 0.0 && cables_outside_length_limits(robot, kd.L) == 0;
}

PoseMetrics evaluate_pose_metrics(const RobotModel& robot, const Pose& pose,
                                  const Vec6& disturbance_half_range,
                                  const InterferenceOptions& interference,
                                  const MetricOptions& options, KinematicsData& kd,
                                  PoseCapability& capability) {
  PoseMetrics pm;
  capability = evaluate_pose(robot, pose, disturbance_half_range, kd);  // runs the IK
  pm.interference = check_interference(robot, pose, kd, interference);
  const Mat6M W = structure_matrix(kd);
  const double L = characteristic_length(robot, options);
  pm.cond_W = condition_number(W, L);
  if (!capability.full_rank) {
    pm.capacity_margin_N = -kInf;
    return pm;
  }
  pm.tension_factor = capability.wrench_closure ? tension_factor(W) : 0.0;
  pm.capacity_margin_N =
      capacity_margin(W, robot.tension_bounds(),
                      gravity_wrench_set(robot, pose.R_world_platform, disturbance_half_range), L);
  return pm;
}

}  // namespace cdpr
