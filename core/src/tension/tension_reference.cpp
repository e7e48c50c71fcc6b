// Reference tension distribution by Ceres: slow, allocates, independent of the null-space
// methods (no factorisation of W is shared with them). Used to check them and as the speed
// baseline.
//
// Why the dual and not Ceres' bounded least squares in t: a penalty |W t - F|^2 is never exact,
// and Ceres' projected trust-region steps stall on this ill-conditioned box problem well above
// the 1e-6 N we need. The Lagrange dual of
//     min 1/2 |t|^2  s.t.  W t = F,  lo <= t <= hi (per cable)
// is, with s = W^T mu,  max_mu  F . mu - sum_i psi_i(s_i),  psi_i(s) = s^2 / 2 inside the bounds
// and linear outside (C^1, convex, piecewise quadratic). Its minimiser mu* gives t* = clip(W^T
// mu*), which satisfies the bounds and stationarity exactly by construction; the gradient W
// clip(W^T mu) - F is the equality residual, so "converged" is measured, not assumed. Ceres' BFGS
// line search minimises the (negated) dual; a few semismooth Newton steps on the gradient with the
// identified free cables then polish it to rounding level. An infeasible wrench makes the dual
// unbounded: the residual stays away from zero, and that is the verdict.
#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr::detail {
namespace {

using MatX6 = Eigen::Matrix<double, Eigen::Dynamic, 6>;

class NegDual final : public ceres::FirstOrderFunction {
 public:
  NegDual(const Mat6M& W, const Vec6& F, const TensionBounds& b)
      : W_(W), F_(F), lo_(b.lo), hi_(b.hi) {}
  int NumParameters() const override { return 6; }
  bool Evaluate(const double* p, double* cost, double* grad) const override {
    const Eigen::Map<const Vec6> mu(p);
    const Eigen::VectorXd s = W_.transpose() * mu;
    double phi = -F_.dot(mu);
    Eigen::VectorXd t(s.size());
    for (Eigen::Index i = 0; i < s.size(); ++i) {
      const double si = s[i], lo = lo_[i], hi = hi_[i];
      if (si < lo) {
        phi += lo * si - 0.5 * lo * lo;
        t[i] = lo;
      } else if (si > hi) {
        phi += hi * si - 0.5 * hi * hi;
        t[i] = hi;
      } else {
        phi += 0.5 * si * si;
        t[i] = si;
      }
    }
    *cost = phi;
    if (grad != nullptr) {
      Eigen::Map<Vec6> g(grad);
      g = W_ * t - F_;
    }
    return std::isfinite(phi);
  }

 private:
  Eigen::Matrix<double, 6, Eigen::Dynamic> W_;
  Vec6 F_;
  Eigen::VectorXd lo_, hi_;
};

Eigen::VectorXd clip(const Eigen::VectorXd& s, const TensionBounds& b) {
  return s.cwiseMax(Eigen::VectorXd(b.lo)).cwiseMin(Eigen::VectorXd(b.hi));
}

}  // namespace

TdResult reference_solve(const Mat6M& W_in, const Vec6& F, const TensionBounds& b, VecM& t) {
  TdResult res;
  const Eigen::Matrix<double, 6, Eigen::Dynamic> W = W_in;
  const Eigen::Index m = W.cols();
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(W * W.transpose());
  if (m < 6 || qr.rank() < 6) {
    t = b.lo;
    res.status = TdStatus::Degenerate;
    return res;
  }
  // Start where W^T mu is the pseudo-inverse solution.
  Vec6 mu = qr.solve(Eigen::VectorXd(F));

  ceres::GradientProblem problem(new NegDual(W_in, F, b));
  ceres::GradientProblemSolver::Options opt;
  opt.line_search_direction_type = ceres::BFGS;
  // Cubic interpolation warns (glog) on the piecewise-quadratic dual; bisection is quiet.
  opt.line_search_interpolation_type = ceres::BISECTION;
  opt.max_num_iterations = 500;
  opt.function_tolerance = 1e-18;
  opt.gradient_tolerance = 1e-12;
  opt.parameter_tolerance = 1e-18;
  opt.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(opt, problem, mu.data(), &summary);
  res.iterations = static_cast<int>(summary.iterations.size());

  auto residual = [&](const Vec6& x) { return Vec6(W * clip(W.transpose() * x, b) - F); };
  Vec6 r = residual(mu);
  const double tol = 1e-9 * std::max(1.0, F.norm());
  for (int it = 0; it < 20 && r.norm() > 1e-3 * tol; ++it) {
    // Semismooth Newton: the generalised Jacobian is W_D W_D^T over the free cables D.
    const Eigen::VectorXd s = W.transpose() * mu;
    Eigen::Matrix<double, 6, Eigen::Dynamic> Wd(6, m);
    Eigen::Index nd = 0;
    for (Eigen::Index i = 0; i < m; ++i)
      if (s[i] > b.lo[i] && s[i] < b.hi[i]) Wd.col(nd++) = W.col(i);
    if (nd == 0) break;
    const Mat6 H = Wd.leftCols(nd) * Wd.leftCols(nd).transpose();
    const Vec6 step = Eigen::ColPivHouseholderQR<Mat6>(H).solve(r);
    double a = 1.0;
    bool improved = false;
    for (int ls = 0; ls < 30; ++ls, a *= 0.5) {
      const Vec6 trial = mu - a * step;
      const Vec6 rt = residual(trial);
      if (rt.norm() < r.norm()) {
        mu = trial;
        r = rt;
        improved = true;
        break;
      }
    }
    ++res.iterations;
    if (!improved) break;
  }
  const Eigen::VectorXd tt = clip(W.transpose() * mu, b);
  t = tt;
  res.status = r.norm() <= tol ? TdStatus::Optimal : TdStatus::Infeasible;
  return res;
}

}  // namespace cdpr::detail
