// Dynamic identification (see identification.hpp) and the helpers shared with the kinematic
// calibration.
#include "cdpr/ident/identification.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <sstream>

#include "cdpr/dynamics/rigid_body.hpp"
#include "cdpr/io/progress.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/errors.hpp"
#include "identification_common.hpp"

namespace cdpr {

bool parse_robust_loss(const std::string& name, RobustLoss& out) {
  if (name == "none") {
    out = RobustLoss::None;
  } else if (name == "huber") {
    out = RobustLoss::Huber;
  } else if (name == "cauchy") {
    out = RobustLoss::Cauchy;
  } else {
    return false;
  }
  return true;
}

const char* to_string(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::None:
      return "none";
    case RobustLoss::Huber:
      return "huber";
    case RobustLoss::Cauchy:
      return "cauchy";
  }
  return "unknown";
}

const Estimate* IdResult::find(const std::string& name) const {
  for (const auto& e : estimates)
    if (e.name == name) return &e;
  return nullptr;
}

namespace detail {

namespace {

// One process-wide glog sink: forwards each message to the live captures, or to stderr when
// no fit is running (so Ceres' messages outside a fit are not lost).
class CaptureSink final : public google::LogSink {
 public:
  void send(google::LogSeverity severity, const char* /*full_filename*/, const char* base_filename,
            int line, const google::LogMessageTime& /*time*/, const char* message,
            std::size_t message_len) override {
    std::ostringstream os;
    os << "IWEF"[std::clamp(static_cast<int>(severity), 0, 3)] << ' ' << base_filename << ':'
       << line << "] " << std::string(message, message_len);
    std::lock_guard<std::mutex> lock(mu_);
    if (live_.empty()) {
      std::fprintf(stderr, "%s\n", os.str().c_str());
      return;
    }
    for (SolverLogCapture* c : live_) c->add(os.str());
  }
  void attach(SolverLogCapture* c) {
    std::lock_guard<std::mutex> lock(mu_);
    live_.push_back(c);
  }
  void detach(SolverLogCapture* c) {
    std::lock_guard<std::mutex> lock(mu_);
    live_.erase(std::remove(live_.begin(), live_.end(), c), live_.end());
  }

 private:
  std::mutex mu_;
  std::vector<SolverLogCapture*> live_;
};

CaptureSink& capture_sink() {
  static CaptureSink* sink = [] {
    // Initialise glog once, with no log files and nothing below FATAL on stderr: the sink is
    // the only consumer. An application that initialised glog itself keeps its destinations.
    if (!google::IsGoogleLoggingInitialized()) {
      google::InitGoogleLogging("cdpr");
      for (int sev = google::GLOG_INFO; sev <= google::GLOG_FATAL; ++sev)
        google::SetLogDestination(sev, "");
    }
    FLAGS_logtostderr = false;
    FLAGS_alsologtostderr = false;
    FLAGS_stderrthreshold = google::GLOG_FATAL;
    auto* s = new CaptureSink;  // never destroyed: glog may log during static destruction
    google::AddLogSink(s);
    return s;
  }();
  return *sink;
}

}  // namespace

SolverLogCapture::SolverLogCapture() { capture_sink().attach(this); }
SolverLogCapture::~SolverLogCapture() { capture_sink().detach(this); }
void SolverLogCapture::add(std::string line) {
  std::lock_guard<std::mutex> lock(mu_);
  lines_.push_back(std::move(line));
}
std::vector<std::string> SolverLogCapture::take() {
  std::lock_guard<std::mutex> lock(mu_);
  return std::move(lines_);
}

void set_status(IdResult& r, bool finite, bool covariance_failed,
                const std::string& residual_problem) {
  std::vector<std::string> why;
  if (!r.solver_usable) why.push_back("Ceres: " + r.message);
  // Ceres rejects a step whose evaluation fails (it logs "Error in evaluating the
  // ResidualBlock" with the NaN / Inf entries) and continues: the solve went through a region
  // where the model is not finite.
  int bad_evals = 0;
  for (const auto& l : r.solver_log)
    if (l.find("Error in evaluating") != std::string::npos ||
        l.find("not finite") != std::string::npos || l.find("NaN") != std::string::npos)
      ++bad_evals;
  if (!finite) why.push_back("non-finite residual or Jacobian at the solution");
  if (bad_evals > 0)
    why.push_back("non-finite residual or Jacobian during the solve (" + std::to_string(bad_evals) +
                  " Ceres messages in solver_log)");
  const Identifiability& id = r.identifiability;
  if (id.rank < id.num_parameters) {
    std::string names;
    for (const auto& n : id.unidentifiable) names += (names.empty() ? "" : ", ") + n;
    why.push_back("rank " + std::to_string(id.rank) + "/" + std::to_string(id.num_parameters) +
                  ": the data do not determine " + (names.empty() ? "some parameters" : names));
  }
  if (covariance_failed) why.push_back("ceres::Covariance failed on the full-rank problem");
  if (!residual_problem.empty()) why.push_back(residual_problem);
  r.failure_reason.clear();
  for (const auto& w : why) r.failure_reason += (r.failure_reason.empty() ? "" : "; ") + w;
  r.success = why.empty();
}

std::string format_g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

IdResult solve_and_summarise(ceres::Problem& problem, ceres::LinearSolverType solver,
                             int num_threads, int max_iterations, long num_samples,
                             long num_residuals) {
  ceres::Solver::Options so;
  so.linear_solver_type = solver;
  so.num_threads = num_threads;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = 1e-15;
  so.gradient_tolerance = 1e-15;
  so.parameter_tolerance = 1e-14;
  so.logging_type = ceres::SILENT;
  // The progress a command installed (cdpr/io/progress.hpp): iterations of at most
  // max_iterations, so a fit that converges early jumps to its end.
  struct Iterations : ceres::IterationCallback {
    int max = 1;
    ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
      char detail[96];
      std::snprintf(detail, sizeof detail, "(iteration %d of at most %d, cost %.3g)", s.iteration,
                    max, s.cost);
      report_progress(s.iteration, max, detail);
      return ceres::SOLVER_CONTINUE;
    }
  } iterations;
  iterations.max = std::max(1, max_iterations);
  so.callbacks.push_back(&iterations);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  IdResult r;
  r.solver_usable = summary.IsSolutionUsable();
  r.success = r.solver_usable;  // until set_status
  r.message = summary.message;
  r.iterations = static_cast<int>(summary.iterations.size()) - 1;
  r.initial_cost = summary.initial_cost;
  r.final_cost = summary.final_cost;
  r.num_samples = static_cast<int>(num_samples);
  r.num_residuals = static_cast<int>(num_residuals);
  return r;
}

double seconds_since(const std::chrono::steady_clock::time_point& t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::unique_ptr<ceres::LossFunction> make_loss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::Huber:
      return std::make_unique<ceres::HuberLoss>(scale);
    case RobustLoss::Cauchy:
      return std::make_unique<ceres::CauchyLoss>(scale);
    case RobustLoss::None:
      break;
  }
  return nullptr;
}

namespace {
VecX column_norms(const MatX& J) {
  VecX n = J.colwise().norm().transpose();
  for (Eigen::Index k = 0; k < n.size(); ++k)
    if (!(n[k] > 0.0)) n[k] = 1.0;
  return n;
}
}  // namespace

Identifiability analyse_jacobian(const MatX& J, const std::vector<std::string>& names,
                                 double rank_tolerance) {
  Identifiability id;
  const auto p = static_cast<int>(J.cols());
  id.num_parameters = p;
  if (p == 0) return id;
  const VecX n = column_norms(J);
  const VecX raw_norm = J.colwise().norm().transpose();
  const MatX Jn = J * n.cwiseInverse().asDiagonal();
  Eigen::JacobiSVD<MatX> svd(Jn, Eigen::ComputeFullV);
  const VecX& s = svd.singularValues();
  const double smax = s.size() > 0 ? s[0] : 0.0;
  int rank = 0;
  for (Eigen::Index k = 0; k < s.size(); ++k)
    if (s[k] > rank_tolerance * smax) ++rank;
  id.rank = rank;
  id.condition_number =
      (rank == p && s[p - 1] > 0.0) ? smax / s[p - 1] : std::numeric_limits<double>::infinity();
  std::vector<bool> flagged(static_cast<std::size_t>(p), false);
  // A parameter the data do not touch at all is a null direction by itself.
  for (int k = 0; k < p; ++k)
    if (!(raw_norm[k] > 0.0)) flagged[static_cast<std::size_t>(k)] = true;
  const MatX& V = svd.matrixV();
  for (int c = rank; c < p; ++c) {
    const VecX v = V.col(c);
    const double vmax = v.cwiseAbs().maxCoeff();
    for (int k = 0; k < p; ++k)
      if (std::abs(v[k]) > 0.1 * vmax) flagged[static_cast<std::size_t>(k)] = true;
  }
  for (int k = 0; k < p; ++k)
    if (flagged[static_cast<std::size_t>(k)])
      id.unidentifiable.push_back(names[static_cast<std::size_t>(k)]);
  return id;
}

MatX pseudo_inverse_covariance(const MatX& J, double rank_tolerance) {
  const VecX n = column_norms(J);
  const MatX Jn = J * n.cwiseInverse().asDiagonal();
  Eigen::JacobiSVD<MatX> svd(Jn, Eigen::ComputeThinV);
  const VecX& s = svd.singularValues();
  const double smax = s.size() > 0 ? s[0] : 0.0;
  VecX inv = VecX::Zero(s.size());
  for (Eigen::Index k = 0; k < s.size(); ++k)
    if (s[k] > rank_tolerance * smax) inv[k] = 1.0 / (s[k] * s[k]);
  const MatX& V = svd.matrixV();
  const MatX Cn = V * inv.asDiagonal() * V.transpose();
  return n.cwiseInverse().asDiagonal() * Cn * n.cwiseInverse().asDiagonal();
}

bool ceres_covariance(ceres::Problem& problem, const std::vector<const double*>& blocks,
                      const std::vector<int>& tangent_sizes, int num_threads, bool dense,
                      MatX& cov) {
  ceres::Covariance::Options co;
  co.num_threads = num_threads;
  co.algorithm_type = dense ? ceres::DENSE_SVD : ceres::SPARSE_QR;
  co.null_space_rank = 0;  // a rank-deficient problem fails here and is handled by the caller
  co.min_reciprocal_condition_number = 1e-14;
  co.apply_loss_function = true;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t i = 0; i < blocks.size(); ++i)
    for (std::size_t j = i; j < blocks.size(); ++j) pairs.emplace_back(blocks[i], blocks[j]);
  if (!covariance.Compute(pairs, &problem)) return false;
  int total = 0;
  std::vector<int> offset;
  for (int t : tangent_sizes) {
    offset.push_back(total);
    total += t;
  }
  cov.setZero(total, total);
  for (std::size_t i = 0; i < blocks.size(); ++i)
    for (std::size_t j = i; j < blocks.size(); ++j) {
      MatX c(tangent_sizes[i], tangent_sizes[j]);
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cr(tangent_sizes[i],
                                                                                tangent_sizes[j]);
      if (!covariance.GetCovarianceBlockInTangentSpace(blocks[i], blocks[j], cr.data()))
        return false;
      c = cr;
      cov.block(offset[i], offset[j], tangent_sizes[i], tangent_sizes[j]) = c;
      cov.block(offset[j], offset[i], tangent_sizes[j], tangent_sizes[i]) = c.transpose();
    }
  return cov.allFinite();
}

void fill_estimates(IdResult& r, const std::vector<std::string>& names, const VecX& values,
                    const MatX& cov) {
  r.estimates.clear();
  for (std::size_t k = 0; k < names.size(); ++k) {
    Estimate e;
    e.name = names[k];
    const auto kk = static_cast<Eigen::Index>(k);
    e.value = values[kk];
    e.identifiable =
        std::find(r.identifiability.unidentifiable.begin(), r.identifiability.unidentifiable.end(),
                  names[k]) == r.identifiability.unidentifiable.end();
    const double var = cov.rows() > kk ? cov(kk, kk) : std::numeric_limits<double>::quiet_NaN();
    e.sigma =
        e.identifiable ? std::sqrt(std::max(var, 0.0)) : std::numeric_limits<double>::infinity();
    r.estimates.push_back(e);
  }
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Dynamics

bool DynIdOptions::validate(std::string* why) const {
  auto no = [why](const char* msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  if (!(loss_scale > 0.0) || !std::isfinite(loss_scale)) return no("loss_scale: expected > 0");
  if (!(tension_sigma_N >= 0.0) || !std::isfinite(tension_sigma_N))
    return no("tension_sigma_N: expected a finite number >= 0");
  if (!(torque_arm_m > 0.0) || !std::isfinite(torque_arm_m))
    return no("torque_arm_m: expected > 0");
  if (num_threads < 1) return no("num_threads: expected at least 1");
  if (max_iterations < 1) return no("max_iterations: expected at least 1");
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) return no("rank_tolerance: expected (0, 1)");
  if (!(outlier_threshold > 0.0)) return no("outlier_threshold: expected > 0");
  if (!(max_reduced_chi2 > 0.0)) return no("max_reduced_chi2: expected > 0");
  if (!(max_relative_residual > 0.0)) return no("max_relative_residual: expected > 0");
  return true;
}

namespace {

using detail::MatX;
using detail::VecX;

// Residual of one sample, r = P (M xddot + H + G - W t - w_b), P the whitening matrix.
// Platform terms: rigid_body_wrench (rigid_body.hpp, the same terms as the plant's
// compute_dynamics) with I_B = L L^T. Cable terms: linear in rho; `cable_per_rho` is
// compute_dynamics' cable contribution at rho = 1.
struct DynResidual {
  Mat3 R;
  Vec3 w, g;
  Vec6 xddot;
  Vec6 Wt;  // W t (measured tensions through the measured pose's structure matrix)
  Vec6 cable_per_rho;
  Mat6 P;

  template <typename T>
  bool operator()(const T* mass, const T* com, const T* chol, const T* rho, const T* bias,
                  T* out) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    using M3 = Eigen::Matrix<T, 3, 3>;
    M3 L = M3::Zero();
    L(0, 0) = exp(chol[0]);
    L(1, 0) = chol[1];
    L(1, 1) = exp(chol[2]);
    L(2, 0) = chol[3];
    L(2, 1) = chol[4];
    L(2, 2) = exp(chol[5]);
    const RigidBodyInWorld<T> body = rigid_body_in_world(mass[0], V3(com[0], com[1], com[2]),
                                                         M3(L * L.transpose()), M3(R.cast<T>()));
    Eigen::Matrix<T, 6, 1> r = rigid_body_wrench(
        body, V3(w.cast<T>()), Eigen::Matrix<T, 6, 1>(xddot.cast<T>()), V3(g.cast<T>()));
    for (int k = 0; k < 6; ++k) r[k] += rho[0] * cable_per_rho[k] - Wt[k] - bias[k];
    Eigen::Map<Eigen::Matrix<T, 6, 1>> o(out);
    o = P.cast<T>() * r;
    return true;
  }
};

using DynCost = ceres::AutoDiffCostFunction<DynResidual, 6, 1, 3, 6, 1, 6>;

std::vector<std::string> dyn_names() {
  return {"mass_kg",
          "com_x_m",
          "com_y_m",
          "com_z_m",
          "Ixx_kg_m2",
          "Iyy_kg_m2",
          "Izz_kg_m2",
          "Ixy_kg_m2",
          "Ixz_kg_m2",
          "Iyz_kg_m2",
          "cable_density_kg_per_m",
          "bias_fx_N",
          "bias_fy_N",
          "bias_fz_N",
          "bias_nx_Nm",
          "bias_ny_Nm",
          "bias_nz_Nm"};
}

// Inertia entries (xx, yy, zz, xy, xz, yz) and their Jacobian w.r.t. the 6 Cholesky parameters.
Mat3 chol_to_inertia(const double* c, Eigen::Matrix<double, 6, 6>* dI) {
  Mat3 L = Mat3::Zero();
  L(0, 0) = std::exp(c[0]);
  L(1, 0) = c[1];
  L(1, 1) = std::exp(c[2]);
  L(2, 0) = c[3];
  L(2, 1) = c[4];
  L(2, 2) = std::exp(c[5]);
  if (dI != nullptr) {
    const int rows[6] = {0, 1, 1, 2, 2, 2}, cols[6] = {0, 0, 1, 0, 1, 2};
    for (int k = 0; k < 6; ++k) {
      Mat3 E = Mat3::Zero();
      E(rows[k], cols[k]) = rows[k] == cols[k] ? L(rows[k], cols[k]) : 1.0;
      const Mat3 d = E * L.transpose() + L * E.transpose();
      (*dI)(0, k) = d(0, 0);
      (*dI)(1, k) = d(1, 1);
      (*dI)(2, k) = d(2, 2);
      (*dI)(3, k) = d(0, 1);
      (*dI)(4, k) = d(0, 2);
      (*dI)(5, k) = d(1, 2);
    }
  }
  return L * L.transpose();
}

}  // namespace

namespace {
IdResult identify_dynamics_from(const RobotModel& nominal, const std::vector<DynSample>& samples,
                                const DynIdOptions& opt, const RobotParams& start,
                                const Vec6& bias0);
}  // namespace

IdResult identify_dynamics(const RobotModel& nominal, const std::vector<DynSample>& samples,
                           const DynIdOptions& opt) {
  if (opt.loss == RobustLoss::None)
    return identify_dynamics_from(nominal, samples, opt, nominal.params(), Vec6::Zero());
  // A robust loss started far from the solution sees every residual as an outlier; start it from
  // the plain least-squares solution instead.
  const auto t0 = std::chrono::steady_clock::now();
  DynIdOptions plain = opt;
  plain.loss = RobustLoss::None;
  IdResult first = identify_dynamics_from(nominal, samples, plain, nominal.params(), Vec6::Zero());
  if (!first.solver_usable || !first.params.inertia_kg_m2.allFinite()) {
    first.failure_reason = "plain least-squares start of the robust fit: " + first.failure_reason;
    return first;
  }
  // Only the inertia's Cholesky factor must exist to start from it (it does: SPD by construction).
  IdResult r = identify_dynamics_from(nominal, samples, opt, first.params, first.bias);
  r.time_s = detail::seconds_since(t0);
  return r;
}

namespace {

// The parameter blocks of the fit, in internal coordinates (inertia by its Cholesky factor).
// Ceres keeps pointers to them, so they stay in place for the whole fit.
struct DynBlocks {
  double mass[1];
  double com[3];
  double chol[6];
  double rho[1];
  double bias[6];
};

// Initialised at `start` (the nominal model, or the plain fit before a robust one).
void init_blocks(const RobotParams& start, const Vec6& bias0, DynBlocks& b) {
  b.mass[0] = start.mass_kg;
  b.com[0] = start.com_platform_m.x();
  b.com[1] = start.com_platform_m.y();
  b.com[2] = start.com_platform_m.z();
  Eigen::LLT<Mat3> llt(start.inertia_kg_m2);
  Mat3 L = llt.matrixL();
  if (llt.info() != Eigen::Success) L = 0.1 * Mat3::Identity();
  b.chol[0] = std::log(L(0, 0));
  b.chol[1] = L(1, 0);
  b.chol[2] = std::log(L(1, 1));
  b.chol[3] = L(2, 0);
  b.chol[4] = L(2, 1);
  b.chol[5] = std::log(L(2, 2));
  b.rho[0] = start.cable_density_kg_per_m;
  for (int k = 0; k < 6; ++k) b.bias[k] = bias0[k];
}

// What the residual blocks leave for the analysis after the solve.
struct DynResiduals {
  std::vector<DynCost*> costs;     // owned by the problem
  std::vector<Mat6> Ps;            // each sample's whitening matrix
  std::vector<double> measured_k;  // |P W t|^2 per sample: the scale of the residual check
};

// One residual block per sample. The cable terms come from compute_dynamics at rho = 1.
DynResiduals add_dyn_residuals(ceres::Problem& problem, ceres::LossFunction* loss,
                               const RobotModel& nominal, const std::vector<DynSample>& samples,
                               const DynIdOptions& opt, DynBlocks& b) {
  const int m = nominal.num_cables();
  const auto n = static_cast<int>(samples.size());
  RobotParams unit = nominal.params();
  unit.cable_density_kg_per_m = 1.0;
  const RobotModel unit_robot(unit, "identification (rho = 1)");
  DynamicsData dd(unit_robot);
  const CableOptions massless{false, false};
  for (int k = 0; k < n; ++k) {
    const DynSample& s = samples[static_cast<std::size_t>(k)];
    if (s.tensions_N.size() != m)
      throw ConfigError("identify_dynamics: sample " + std::to_string(k) + ": expected " +
                        std::to_string(m) + " tensions, got " +
                        std::to_string(s.tensions_N.size()));
  }
  DynResiduals out;
  out.costs.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const DynSample& s = samples[static_cast<std::size_t>(k)];
    auto* res = new DynResidual;
    res->R = s.pose.R_world_platform;
    res->w = s.twist.tail<3>();
    res->xddot = s.accel;
    res->g = nominal.gravity_m_s2();
    compute_dynamics(unit_robot, massless, s.pose, s.twist, dd);
    const Vec6 rigid = inverse_dynamics(dd, s.accel);
    res->Wt = -(dd.kin.J.transpose() * s.tensions_N);
    if (opt.cables.inertia || opt.cables.weight) {
      compute_dynamics(unit_robot, opt.cables, s.pose, s.twist, dd);
      res->cable_per_rho = inverse_dynamics(dd, s.accel) - rigid;
    } else {
      res->cable_per_rho.setZero();
    }
    if (opt.tension_sigma_N > 0.0) {
      const Mat6M W = -dd.kin.J.transpose();
      const Mat6 S = opt.tension_sigma_N * opt.tension_sigma_N * (W * W.transpose());
      Eigen::LLT<Mat6> llt(S);
      res->P = llt.matrixL().solve(Mat6::Identity());
    } else {
      res->P.setIdentity();
      res->P.bottomRightCorner<3, 3>() /= opt.torque_arm_m;
    }
    out.Ps.push_back(res->P);
    out.measured_k.push_back((res->P * res->Wt).squaredNorm());
    auto* cost = new DynCost(res);
    out.costs.push_back(cost);
    problem.AddResidualBlock(cost, loss, b.mass, b.com, b.chol, b.rho, b.bias);
  }
  return out;
}

// Raw residuals and Jacobian (no loss) at the solution, in the 17 internal coordinates, and the
// sums the residual check and the per-component RMS need.
struct DynEvaluation {
  MatX Jint;
  VecX raw;
  Vec6 sumsq = Vec6::Zero();
  double check_sq = 0.0, check_measured_sq = 0.0;
  int check_n = 0;
};

DynEvaluation evaluate_dyn_residuals(const DynResiduals& res, const DynBlocks& b,
                                     const DynIdOptions& opt, int n, int& num_outliers) {
  DynEvaluation ev;
  ev.Jint.resize(6 * n, 17);
  ev.raw.resize(6 * n);
  const double* params[5] = {b.mass, b.com, b.chol, b.rho, b.bias};
  for (int k = 0; k < n; ++k) {
    double r6[6];
    Eigen::Matrix<double, 6, 1, Eigen::ColMajor> jm;
    Eigen::Matrix<double, 6, 3, Eigen::RowMajor> jc;
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> jl;
    Eigen::Matrix<double, 6, 1, Eigen::ColMajor> jr;
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> jb;
    // Evaluate fills them all; zeroed anyway, since GCC inlining it here cannot tell
    // (-Wmaybe-uninitialized).
    jm.setZero();
    jc.setZero();
    jl.setZero();
    jr.setZero();
    jb.setZero();
    double* jac[5] = {jm.data(), jc.data(), jl.data(), jr.data(), jb.data()};
    res.costs[static_cast<std::size_t>(k)]->Evaluate(params, r6, jac);
    const Eigen::Map<const Vec6> rv(r6);
    ev.raw.segment<6>(6 * k) = rv;
    ev.Jint.block<6, 1>(6 * k, 0) = jm;
    ev.Jint.block<6, 3>(6 * k, 1) = jc;
    ev.Jint.block<6, 6>(6 * k, 4) = jl;
    ev.Jint.block<6, 1>(6 * k, 10) = jr;
    ev.Jint.block<6, 6>(6 * k, 11) = jb;
    const Vec6 unwhitened = res.Ps[static_cast<std::size_t>(k)].inverse() * rv;
    ev.sumsq += unwhitened.cwiseAbs2();
    const bool outlier = rv.norm() > opt.outlier_threshold;
    if (outlier) ++num_outliers;
    // The residual check: a robust loss rejects its outliers by design, so it judges the rest.
    if (!outlier || opt.loss == RobustLoss::None) {
      ev.check_sq += rv.squaredNorm();
      ev.check_measured_sq += res.measured_k[static_cast<std::size_t>(k)];
      ++ev.check_n;
    }
  }
  return ev;
}

// Empty, or why the residuals are too large for the fit to be trusted ("Honest status").
std::string dyn_residual_problem(const IdResult& r, const DynIdOptions& opt,
                                 const DynEvaluation& ev, int p) {
  std::string residual_problem;
  if (r.sigma_from_residuals) {
    const double rel = r.relative_residual;
    if (!(rel <= opt.max_relative_residual))
      residual_problem = "residual RMS " + detail::format_g(100.0 * rel) +
                         " % of the measured wrench's, above " +
                         detail::format_g(100.0 * opt.max_relative_residual) +
                         " % (tensions not applied, e.g. commands to slack cables?)";
  } else if (const double chi2 = 6 * ev.check_n > p ? ev.check_sq / (6 * ev.check_n - p) : 0.0;
             !(chi2 <= opt.max_reduced_chi2)) {
    residual_problem = "reduced chi-square " + detail::format_g(chi2) + ", above " +
                       detail::format_g(opt.max_reduced_chi2) +
                       ": the residuals are far above the given tension sigma";
  }
  return residual_problem;
}

// Covariance of the reported parameters `keep`: ceres::Covariance in internal coordinates,
// mapped through T; the pseudo-inverse of Jrep when Ceres cannot (rank-deficient problem).
// covariance_failed: Ceres failed on a full-rank problem.
MatX dyn_covariance(ceres::Problem& problem, const DynBlocks& b, const DynIdOptions& opt,
                    bool use_rho, const std::vector<int>& keep,
                    const Eigen::Matrix<double, 17, 17>& T, const MatX& Jrep, double scale,
                    bool finite, IdResult& r, bool& covariance_failed) {
  std::vector<const double*> blocks;
  std::vector<int> sizes;
  std::vector<int> internal_cols;
  auto add_block = [&](const double* block, int size, int first) {
    blocks.push_back(block);
    sizes.push_back(size);
    for (int i = 0; i < size; ++i) internal_cols.push_back(first + i);
  };
  add_block(b.mass, 1, 0);
  if (opt.fit_com) add_block(b.com, 3, 1);
  if (opt.fit_inertia) add_block(b.chol, 6, 4);
  if (use_rho) add_block(b.rho, 1, 10);
  if (opt.fit_bias) add_block(b.bias, 6, 11);
  MatX cov_int;
  MatX cov_rep;
  const bool full_rank = r.identifiability.rank == r.identifiability.num_parameters;
  covariance_failed = false;
  if (full_rank && finite &&
      detail::ceres_covariance(problem, blocks, sizes, opt.num_threads, true, cov_int)) {
    MatX Tk(static_cast<Eigen::Index>(keep.size()), static_cast<Eigen::Index>(keep.size()));
    for (std::size_t i = 0; i < keep.size(); ++i)
      for (std::size_t j = 0; j < keep.size(); ++j)
        Tk(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
            T(keep[i], internal_cols[j]);
    cov_rep = scale * (Tk * cov_int * Tk.transpose());
    r.covariance_ok = true;
  } else {
    covariance_failed = full_rank;
    if (finite) cov_rep = scale * detail::pseudo_inverse_covariance(Jrep, opt.rank_tolerance);
  }
  return cov_rep;
}

IdResult identify_dynamics_from(const RobotModel& nominal, const std::vector<DynSample>& samples,
                                const DynIdOptions& opt, const RobotParams& start,
                                const Vec6& bias0) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string why;
  if (!opt.validate(&why)) throw ConfigError("identify_dynamics: options: " + why);
  detail::SolverLogCapture capture;
  const bool use_rho = opt.fit_density && (opt.cables.inertia || opt.cables.weight);
  const int p = 1 + (opt.fit_com ? 3 : 0) + (opt.fit_inertia ? 6 : 0) + (use_rho ? 1 : 0) +
                (opt.fit_bias ? 6 : 0);
  const auto n = static_cast<int>(samples.size());
  if (6 * n < p + 1)
    throw ConfigError("identify_dynamics: " + std::to_string(n) + " samples, expected at least " +
                      std::to_string((p + 6) / 6 + 1) + " for " + std::to_string(p) +
                      " parameters");

  DynBlocks b;
  init_blocks(start, bias0, b);
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::unique_ptr<ceres::LossFunction> loss_owner = detail::make_loss(opt.loss, opt.loss_scale);
  // Problem takes ownership of the loss once; the raw pointer serves every block.
  const DynResiduals residuals =
      add_dyn_residuals(problem, loss_owner.get(), nominal, samples, opt, b);
  loss_owner.release();
  problem.SetParameterLowerBound(b.mass, 0, 0.0);
  problem.SetParameterLowerBound(b.rho, 0, 0.0);
  if (!opt.fit_com) problem.SetParameterBlockConstant(b.com);
  if (!opt.fit_inertia) problem.SetParameterBlockConstant(b.chol);
  if (!use_rho) problem.SetParameterBlockConstant(b.rho);
  if (!opt.fit_bias) problem.SetParameterBlockConstant(b.bias);

  IdResult r = detail::solve_and_summarise(problem, ceres::DENSE_QR, opt.num_threads,
                                           opt.max_iterations, n, 6L * n);

  // The free parameters among the 17 reported ones.
  std::vector<std::string> all = dyn_names();
  std::vector<int> keep;  // indices into the 17 reported parameters
  keep.push_back(0);
  if (opt.fit_com) keep.insert(keep.end(), {1, 2, 3});
  if (opt.fit_inertia) keep.insert(keep.end(), {4, 5, 6, 7, 8, 9});
  if (use_rho) keep.push_back(10);
  if (opt.fit_bias) keep.insert(keep.end(), {11, 12, 13, 14, 15, 16});
  // Full 17-column Jacobian in the internal coordinates, then mapped and sub-selected.
  Eigen::Matrix<double, 17, 17> T = Eigen::Matrix<double, 17, 17>::Identity();
  Eigen::Matrix<double, 6, 6> dI;
  const Mat3 I = chol_to_inertia(b.chol, &dI);
  T.block<6, 6>(4, 4) = dI;
  const DynEvaluation ev = evaluate_dyn_residuals(residuals, b, opt, n, r.num_outliers);
  for (int c = 0; c < 6; ++c) r.residual_rms.push_back(std::sqrt(ev.sumsq[c] / n));
  const MatX Tinv = T.inverse();
  const MatX Jrep_full = ev.Jint * Tinv;  // d r / d(reported)
  MatX Jrep(6 * n, static_cast<Eigen::Index>(keep.size()));
  std::vector<std::string> names;
  for (std::size_t c = 0; c < keep.size(); ++c) {
    Jrep.col(static_cast<Eigen::Index>(c)) = Jrep_full.col(keep[c]);
    names.push_back(all[static_cast<std::size_t>(keep[c])]);
  }
  r.identifiability = detail::analyse_jacobian(Jrep, names, opt.rank_tolerance);
  const int dof = 6 * n - p;
  r.reduced_chi2 = dof > 0 ? ev.raw.squaredNorm() / dof : 0.0;
  r.sigma_from_residuals = !(opt.tension_sigma_N > 0.0);
  const double scale = r.sigma_from_residuals ? r.reduced_chi2 : 1.0;
  const bool finite = ev.raw.allFinite() && ev.Jint.allFinite();
  r.relative_residual =
      ev.check_measured_sq > 0.0 ? std::sqrt(ev.check_sq / ev.check_measured_sq) : 0.0;
  const std::string residual_problem = dyn_residual_problem(r, opt, ev, p);

  bool covariance_failed = false;
  const MatX cov_rep =
      dyn_covariance(problem, b, opt, use_rho, keep, T, Jrep, scale, finite, r, covariance_failed);

  VecX vals_full(17);
  vals_full << b.mass[0], b.com[0], b.com[1], b.com[2], I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2),
      I(1, 2), b.rho[0], b.bias[0], b.bias[1], b.bias[2], b.bias[3], b.bias[4], b.bias[5];
  VecX vals(static_cast<Eigen::Index>(keep.size()));
  for (std::size_t c = 0; c < keep.size(); ++c)
    vals[static_cast<Eigen::Index>(c)] = vals_full[keep[c]];
  detail::fill_estimates(r, names, vals, cov_rep);

  r.params = nominal.params();
  r.params.mass_kg = b.mass[0];
  r.params.com_platform_m = Vec3(b.com[0], b.com[1], b.com[2]);
  r.params.inertia_kg_m2 = I;
  r.params.cable_density_kg_per_m = b.rho[0];
  r.bias = Eigen::Map<const Vec6>(b.bias);
  r.solver_log = capture.take();
  detail::set_status(r, finite, covariance_failed, residual_problem);
  r.time_s = detail::seconds_since(t0);
  return r;
}
}  // namespace

ChainResult identify_chain(const RobotModel& nominal, const std::vector<KinSample>& kin,
                           const std::vector<DynSample>& dyn, const KinCalOptions& kin_options,
                           const DynIdOptions& dyn_options) {
  ChainResult c;
  c.kinematics = calibrate_kinematics(nominal, kin, kin_options);
  if (!c.kinematics.success) {
    c.failure_reason =
        "calibration failed (" + c.kinematics.failure_reason + "); the dynamic fit was not run";
    c.dynamics.failure_reason = "not run: the calibration failed";
    return c;
  }
  // The calibrated geometry (anchors) with the nominal inertial parameters as the start.
  const RobotModel calibrated(c.kinematics.params, nominal.name() + " (calibrated)");
  c.dynamics = identify_dynamics(calibrated, dyn, dyn_options);
  c.success = c.dynamics.success;
  if (!c.success) c.failure_reason = "dynamic fit failed: " + c.dynamics.failure_reason;
  return c;
}

std::vector<DynSample> synthesize_dynamics(const RobotModel& truth, const CableOptions& cables,
                                           const Trajectory& traj, double rate_hz,
                                           const Vec6& bias) {
  std::vector<DynSample> out;
  DynamicsData d(truth);
  const auto n = static_cast<long>(std::floor(traj.duration_s() * rate_hz)) + 1;
  Reference ref;
  for (long k = 0; k < n; ++k) {
    DynSample s;
    s.t_s = static_cast<double>(k) / rate_hz;
    traj.evaluate(s.t_s, ref);
    s.pose = ref.pose;
    s.twist = ref.twist;
    s.accel = ref.accel;
    compute_dynamics(truth, cables, s.pose, s.twist, d);
    const Vec6 F = inverse_dynamics(d, s.accel) - bias;  // W t + w_b = M a + H + G
    const Mat6M W = -d.kin.J.transpose();
    const Mat6 WWt = W * W.transpose();
    s.tensions_N = W.transpose() * WWt.ldlt().solve(F);
    out.push_back(s);
  }
  return out;
}

}  // namespace cdpr
