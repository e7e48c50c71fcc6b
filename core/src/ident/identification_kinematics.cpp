// Kinematic calibration (see identification.hpp): frame anchors, platform anchors and encoder
// length offsets from measured cable lengths, with measured or unknown poses.
#include <ceres/manifold.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "cdpr/ident/identification.hpp"
#include "cdpr/kinematics/cable_length.hpp"
#include "cdpr/kinematics/forward_kinematics.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/errors.hpp"
#include "identification_common.hpp"

namespace cdpr {

bool KinCalOptions::validate(std::string* why) const {
  auto no = [why](const char* msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  if (!(loss_scale > 0.0) || !std::isfinite(loss_scale)) return no("loss_scale: expected > 0");
  if (!(length_sigma_m >= 0.0) || !std::isfinite(length_sigma_m))
    return no("length_sigma_m: expected a finite number >= 0");
  if (num_threads < 1) return no("num_threads: expected at least 1");
  if (max_iterations < 1) return no("max_iterations: expected at least 1");
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) return no("rank_tolerance: expected (0, 1)");
  if (!(outlier_threshold > 0.0)) return no("outlier_threshold: expected > 0");
  if (!(max_reduced_chi2 > 0.0)) return no("max_reduced_chi2: expected > 0");
  if (!(max_residual_rms_m > 0.0)) return no("max_residual_rms_m: expected > 0");
  if (mode == KinCalMode::MeasuredPoses && !fit_frame_anchors && !fit_platform_anchors &&
      !fit_offsets)
    return no("nothing to fit: enable frame anchors, platform anchors or offsets");
  return true;
}

namespace {

using detail::MatX;
using detail::VecX;

// Reading = L + d with L the cable length model (cable_length.hpp, paper eqs. 1-2).
// Measured pose: p, R are data.
struct LengthResidualKnownPose {
  Vec3 p;
  Mat3 R;
  double L_meas, inv_sigma;
  template <typename T>
  bool operator()(const T* a, const T* b, const T* d, T* r) const {
    const T L = cable_length(Vec3T<T>(p.cast<T>()), R.cast<T>().eval(), Vec3T<T>(a[0], a[1], a[2]),
                             Vec3T<T>(b[0], b[1], b[2]));
    r[0] = (L + d[0] - L_meas) * inv_sigma;
    return true;
  }
};

// Unknown pose: position block (3) and Eigen-ordered unit quaternion block (x, y, z, w).
struct LengthResidualFreePose {
  double L_meas, inv_sigma;
  template <typename T>
  bool operator()(const T* p, const T* q, const T* a, const T* b, const T* d, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_world_platform(q);
    const T L = cable_length(Vec3T<T>(p[0], p[1], p[2]), q_world_platform,
                             Vec3T<T>(a[0], a[1], a[2]), Vec3T<T>(b[0], b[1], b[2]));
    r[0] = (L + d[0] - L_meas) * inv_sigma;
    return true;
  }
};

// The fit's parameter blocks: per cable a_i, b_i (3) and d_i (1); with unknown poses, per sample
// p (3) and q (4, Eigen order x, y, z, w). Ceres keeps pointers into them, so none is resized
// once the problem is built.
struct KinBlocks {
  std::vector<std::array<double, 3>> a, b;
  std::vector<double> d;
  std::vector<std::array<double, 3>> pp;
  std::vector<std::array<double, 4>> qq;
};

// The nominal anchors, zero offsets and (free poses) forward-kinematics guesses of the poses.
KinBlocks init_kin_blocks(const RobotModel& nominal, const std::vector<KinSample>& samples,
                          bool free_pose) {
  const int m = nominal.num_cables();
  KinBlocks blk;
  blk.a.resize(static_cast<std::size_t>(m));
  blk.b.resize(blk.a.size());
  blk.d.assign(static_cast<std::size_t>(m), 0.0);
  for (int i = 0; i < m; ++i) {
    for (int c = 0; c < 3; ++c) {
      blk.a[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)] =
          nominal.frame_anchors()(c, i);
      blk.b[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)] =
          nominal.platform_anchors()(c, i);
    }
  }
  // Pose blocks (OffsetsOnly): initial guesses by forward kinematics with zero offsets.
  if (free_pose) {
    Pose guess;
    guess.p_world = Vec3::Zero();
    for (const auto& s : samples) {
      FkResult fk = forward_kinematics_lm(nominal, s.L_m, guess);
      if (!(fk.pose.p_world.allFinite())) fk.pose = guess;
      const Quat q(fk.pose.R_world_platform);
      blk.pp.push_back({fk.pose.p_world.x(), fk.pose.p_world.y(), fk.pose.p_world.z()});
      blk.qq.push_back({q.x(), q.y(), q.z(), q.w()});
      guess = fk.pose;
    }
  }
  return blk;
}

// The residual blocks, one per length, in the order sample k, cable i (index k m + i).
struct KinResiduals {
  std::vector<ceres::CostFunction*> costs;  // owned by the problem
  std::vector<std::vector<double*>> block_lists;
};

KinResiduals add_kin_residuals(ceres::Problem& problem, ceres::LossFunction* loss,
                               const std::vector<KinSample>& samples, const KinCalOptions& opt,
                               int m, bool free_pose, double inv_sigma, KinBlocks& blk) {
  const auto n = static_cast<int>(samples.size());
  KinResiduals out;
  ceres::Manifold* qman = free_pose ? new ceres::EigenQuaternionManifold : nullptr;
  for (int k = 0; k < n; ++k) {
    const KinSample& s = samples[static_cast<std::size_t>(k)];
    for (int i = 0; i < m; ++i) {
      const auto iu = static_cast<std::size_t>(i);
      std::vector<double*> blocks;
      ceres::CostFunction* cost;
      if (free_pose) {
        auto* f = new LengthResidualFreePose{s.L_m[i], inv_sigma};
        cost = new ceres::AutoDiffCostFunction<LengthResidualFreePose, 1, 3, 4, 3, 3, 1>(f);
        const auto ku = static_cast<std::size_t>(k);
        blocks = {blk.pp[ku].data(), blk.qq[ku].data(), blk.a[iu].data(), blk.b[iu].data(),
                  &blk.d[iu]};
      } else {
        auto* f = new LengthResidualKnownPose{s.pose.p_world, s.pose.R_world_platform, s.L_m[i],
                                              inv_sigma};
        cost = new ceres::AutoDiffCostFunction<LengthResidualKnownPose, 1, 3, 3, 1>(f);
        blocks = {blk.a[iu].data(), blk.b[iu].data(), &blk.d[iu]};
      }
      problem.AddResidualBlock(cost, loss, blocks);
      out.costs.push_back(cost);
      out.block_lists.push_back(blocks);
    }
  }
  if (free_pose)
    for (auto& q : blk.qq) problem.SetManifold(q.data(), qman);
  for (int i = 0; i < m; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    if (!opt.fit_frame_anchors) problem.SetParameterBlockConstant(blk.a[iu].data());
    if (!opt.fit_platform_anchors) problem.SetParameterBlockConstant(blk.b[iu].data());
    if (!opt.fit_offsets) problem.SetParameterBlockConstant(&blk.d[iu]);
  }
  return out;
}

// Reported parameters: [a (3m)] [b (3m)] [d (m)], those fitted; base_b, base_d: the first
// column of b and d.
struct KinReported {
  std::vector<std::string> names;
  std::vector<double> values;
  std::vector<const double*> blocks;
  std::vector<int> sizes;
  int base_b = 0, base_d = 0;
};

KinReported reported_parameters(const KinCalOptions& opt, int m, const KinBlocks& blk) {
  KinReported rep;
  rep.base_b = opt.fit_frame_anchors ? 3 * m : 0;
  rep.base_d = rep.base_b + (opt.fit_platform_anchors ? 3 * m : 0);
  const char* axis[3] = {"x", "y", "z"};
  if (opt.fit_frame_anchors)
    for (int i = 0; i < m; ++i) {
      rep.blocks.push_back(blk.a[static_cast<std::size_t>(i)].data());
      rep.sizes.push_back(3);
      for (int c = 0; c < 3; ++c) {
        rep.names.push_back("a" + std::to_string(i + 1) + "_" + axis[c] + "_m");
        rep.values.push_back(blk.a[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)]);
      }
    }
  if (opt.fit_platform_anchors)
    for (int i = 0; i < m; ++i) {
      rep.blocks.push_back(blk.b[static_cast<std::size_t>(i)].data());
      rep.sizes.push_back(3);
      for (int c = 0; c < 3; ++c) {
        rep.names.push_back("b" + std::to_string(i + 1) + "_" + axis[c] + "_m");
        rep.values.push_back(blk.b[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)]);
      }
    }
  if (opt.fit_offsets)
    for (int i = 0; i < m; ++i) {
      rep.blocks.push_back(&blk.d[static_cast<std::size_t>(i)]);
      rep.sizes.push_back(1);
      rep.names.push_back("offset" + std::to_string(i + 1) + "_m");
      rep.values.push_back(blk.d[static_cast<std::size_t>(i)]);
    }
  return rep;
}

// Raw residuals and their Jacobian w.r.t. the reported parameters at the solution, and the
// sums the residual check and the per-cable RMS need.
struct KinEvaluation {
  MatX Jrep;
  VecX raw;
  std::vector<double> sumsq;
  double check_sq = 0.0;  // whitened, over the residuals the check judges
  long check_n = 0;
};

// With free poses, each sample's rows are projected onto the orthogonal complement of its pose
// columns (the poses are eliminated exactly: the result spans what the data say about the
// parameters).
KinEvaluation evaluate_kin_residuals(const KinResiduals& res, const KinBlocks& blk,
                                     const KinReported& rep, const KinCalOptions& opt, int m, int n,
                                     bool free_pose, double inv_sigma, int& num_outliers) {
  const auto np = static_cast<Eigen::Index>(rep.names.size());
  KinEvaluation ev;
  ev.Jrep = MatX::Zero(m * n, np);
  ev.raw.resize(m * n);
  ev.sumsq.assign(static_cast<std::size_t>(m), 0.0);
  auto col_a = [&](int i) { return 3 * i; };
  ceres::EigenQuaternionManifold qm;
  for (int k = 0; k < n; ++k) {
    Eigen::Matrix<double, Eigen::Dynamic, 6> Jpose(m, 6);
    for (int i = 0; i < m; ++i) {
      const std::size_t idx = static_cast<std::size_t>(k * m + i);
      const std::vector<double*>& bl = res.block_lists[idx];
      double r;
      double jp[3], jq[4], ja[3], jb[3], jd[1];
      std::vector<double*> jac =
          free_pose ? std::vector<double*>{jp, jq, ja, jb, jd} : std::vector<double*>{ja, jb, jd};
      res.costs[idx]->Evaluate(bl.data(), &r, jac.data());
      const int row = k * m + i;
      ev.raw[row] = r;
      ev.sumsq[static_cast<std::size_t>(i)] += (r / inv_sigma) * (r / inv_sigma);
      const bool outlier = std::abs(r) > opt.outlier_threshold;
      if (outlier) ++num_outliers;
      // The residual check: a robust loss rejects its outliers by design, so it judges the rest.
      if (!outlier || opt.loss == RobustLoss::None) {
        ev.check_sq += r * r;
        ++ev.check_n;
      }
      if (opt.fit_frame_anchors)
        for (int c = 0; c < 3; ++c) ev.Jrep(row, col_a(i) + c) = ja[c];
      if (opt.fit_platform_anchors)
        for (int c = 0; c < 3; ++c) ev.Jrep(row, rep.base_b + 3 * i + c) = jb[c];
      if (opt.fit_offsets) ev.Jrep(row, rep.base_d + i) = jd[0];
      if (free_pose) {
        double plus[12];
        qm.PlusJacobian(blk.qq[static_cast<std::size_t>(k)].data(), plus);
        const Eigen::Map<const Eigen::Matrix<double, 4, 3, Eigen::RowMajor>> P(plus);
        const Eigen::Map<const Eigen::Matrix<double, 1, 4>> Jq(jq);
        for (int c = 0; c < 3; ++c) Jpose(i, c) = jp[c];
        Jpose.block<1, 3>(i, 3) = Jq * P;
      }
    }
    if (free_pose) {
      // Projector onto the complement of range(Jpose).
      const Eigen::ColPivHouseholderQR<MatX> qr(Jpose);
      const MatX Q = qr.householderQ() * MatX::Identity(m, m);
      const auto rk = static_cast<Eigen::Index>(qr.rank());
      const MatX U = Q.leftCols(rk);
      MatX block = ev.Jrep.middleRows(k * m, m);
      block -= U * (U.transpose() * block);
      ev.Jrep.middleRows(k * m, m) = block;
    }
  }
  return ev;
}

// Empty, or why the residuals are too large for the fit to be trusted ("Honest status").
std::string kin_residual_problem(const IdResult& r, const KinCalOptions& opt,
                                 const KinEvaluation& ev, int needed) {
  std::string residual_problem;
  const double check_chi2 =
      ev.check_n > needed ? ev.check_sq / static_cast<double>(ev.check_n - needed) : 0.0;
  if (r.sigma_from_residuals) {
    const double rms =
        ev.check_n > 0 ? std::sqrt(ev.check_sq / static_cast<double>(ev.check_n)) : 0.0;
    if (!(rms <= opt.max_residual_rms_m)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "length residual RMS %.3g m, above %.3g m", rms,
                    opt.max_residual_rms_m);
      residual_problem = buf;
    }
  } else if (!(check_chi2 <= opt.max_reduced_chi2)) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "reduced chi-square %.3g, above %.3g: the residuals are far above the given "
                  "length sigma",
                  check_chi2, opt.max_reduced_chi2);
    residual_problem = buf;
  }
  return residual_problem;
}

}  // namespace

IdResult calibrate_kinematics(const RobotModel& nominal, const std::vector<KinSample>& samples,
                              const KinCalOptions& opt_in) {
  const auto t0 = std::chrono::steady_clock::now();
  KinCalOptions opt = opt_in;
  if (opt.mode == KinCalMode::OffsetsOnly) opt.fit_offsets = true;
  std::string why;
  if (!opt.validate(&why)) throw ConfigError("calibrate_kinematics: options: " + why);
  detail::SolverLogCapture capture;
  const int m = nominal.num_cables();
  const auto n = static_cast<int>(samples.size());
  const bool free_pose = opt.mode == KinCalMode::OffsetsOnly;
  const int p = m * ((opt.fit_frame_anchors ? 3 : 0) + (opt.fit_platform_anchors ? 3 : 0) +
                     (opt.fit_offsets ? 1 : 0));
  const int needed = free_pose ? (p + 6 * n) : p;
  if (n < 1 || m * n < needed + 1)
    throw ConfigError("calibrate_kinematics: " + std::to_string(n) + " samples (" +
                      std::to_string(m * n) + " lengths) for " + std::to_string(needed) +
                      " unknowns: expected more samples");
  for (int k = 0; k < n; ++k)
    if (samples[static_cast<std::size_t>(k)].L_m.size() != m)
      throw ConfigError("calibrate_kinematics: sample " + std::to_string(k) + ": expected " +
                        std::to_string(m) + " lengths");

  KinBlocks blk = init_kin_blocks(nominal, samples, free_pose);
  const double inv_sigma = opt.length_sigma_m > 0.0 ? 1.0 / opt.length_sigma_m : 1.0;
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::LossFunction* loss = detail::make_loss(opt.loss, opt.loss_scale).release();
  const KinResiduals residuals =
      add_kin_residuals(problem, loss, samples, opt, m, free_pose, inv_sigma, blk);

  IdResult r =
      detail::solve_and_summarise(problem, free_pose ? ceres::DENSE_SCHUR : ceres::DENSE_QR,
                                  opt.num_threads, opt.max_iterations, n, static_cast<long>(m) * n);

  const KinReported rep = reported_parameters(opt, m, blk);
  const auto np = static_cast<Eigen::Index>(rep.names.size());
  const KinEvaluation ev =
      evaluate_kin_residuals(residuals, blk, rep, opt, m, n, free_pose, inv_sigma, r.num_outliers);
  for (int i = 0; i < m; ++i)
    r.residual_rms.push_back(std::sqrt(ev.sumsq[static_cast<std::size_t>(i)] / n));
  r.identifiability = detail::analyse_jacobian(ev.Jrep, rep.names, opt.rank_tolerance);
  const int dof = m * n - needed;
  r.reduced_chi2 = dof > 0 ? ev.raw.squaredNorm() / dof : 0.0;
  r.sigma_from_residuals = !(opt.length_sigma_m > 0.0);
  const double scale = r.sigma_from_residuals ? r.reduced_chi2 : 1.0;
  const bool finite = ev.raw.allFinite() && ev.Jrep.allFinite();
  const std::string residual_problem = kin_residual_problem(r, opt, ev, needed);

  MatX cov;
  const bool full_rank = r.identifiability.rank == r.identifiability.num_parameters;
  const long tangent = np + (free_pose ? 6L * n : 0L);
  bool covariance_failed = false;
  if (full_rank && finite &&
      detail::ceres_covariance(problem, rep.blocks, rep.sizes, opt.num_threads, tangent <= 1500,
                               cov)) {
    r.covariance_ok = true;
    cov *= scale;
  } else {
    covariance_failed = full_rank;
    if (finite) cov = scale * detail::pseudo_inverse_covariance(ev.Jrep, opt.rank_tolerance);
  }
  detail::fill_estimates(r, rep.names, Eigen::Map<const VecX>(rep.values.data(), np), cov);

  r.params = nominal.params();
  for (int i = 0; i < m; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    r.params.frame_anchors_m[iu] = Vec3(blk.a[iu][0], blk.a[iu][1], blk.a[iu][2]);
    r.params.platform_anchors_m[iu] = Vec3(blk.b[iu][0], blk.b[iu][1], blk.b[iu][2]);
  }
  r.solver_log = capture.take();
  detail::set_status(r, finite, covariance_failed, residual_problem);
  r.time_s = detail::seconds_since(t0);
  return r;
}

double geometry_residual_rms_m(const RobotModel& robot, const std::vector<KinSample>& samples) {
  KinematicsData kd(robot);
  double sum2 = 0.0;
  long count = 0;
  for (const KinSample& k : samples) {
    inverse_kinematics(robot, k.pose, kd);
    sum2 += (kd.L - k.L_m).squaredNorm();
    count += robot.num_cables();
  }
  return count > 0 ? std::sqrt(sum2 / static_cast<double>(count)) : 0.0;
}

}  // namespace cdpr
