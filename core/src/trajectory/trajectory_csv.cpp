// Sampled trajectories read from CSV: parsing and validation, the cubic smoothing spline
// (Reinsch 1967), and the piecewise-quintic evaluation used in the control loop.
#include <Eigen/Sparse>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>

#include "cdpr/io/input_limits.hpp"
#include "cdpr/trajectory/trajectory.hpp"

namespace cdpr {
namespace {

constexpr double kUnitQuatTol = 1e-6;
constexpr int kChannels = 7;  // x, y, z, qw, qx, qy, qz
constexpr int kCoeffs = 6;    // quintic pieces

// Column names in the order of the internal table: t, pose (7), velocity (6), acceleration (6).
constexpr int kNumNames = 20;
constexpr std::array<const char*, kNumNames> kNames = {
    "t",  "x",  "y",  "z",  "qw", "qx", "qy", "qz",     "vx",     "vy",
    "vz", "wx", "wy", "wz", "ax", "ay", "az", "alphax", "alphay", "alphaz"};
constexpr int kVelFirst = 8;
constexpr int kAccFirst = 14;

std::string fmt(double v) {  // shortest text that reads back as v
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string name_list(int first, int count) {
  std::string s;
  for (int i = first; i < first + count; ++i) s += (s.empty() ? "" : ", ") + std::string(kNames[i]);
  return s;
}

/// Hamilton product of quaternions stored as [w, x, y, z] (Eigen's convention, R v = q v q^*).
Eigen::Vector4d qmul(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  const Vec3 av = a.tail<3>(), bv = b.tail<3>();
  Eigen::Vector4d r;
  r[0] = a[0] * b[0] - av.dot(bv);
  r.tail<3>() = a[0] * bv + b[0] * av + av.cross(bv);
  return r;
}

Eigen::Vector4d pure(const Vec3& v) { return Eigen::Vector4d(0.0, v.x(), v.y(), v.z()); }

/// vec(a b^*) for [w, x, y, z] quaternions, without forming the product.
Vec3 vec_mul_conj(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  const Vec3 av = a.tail<3>(), bv = b.tail<3>();
  return b[0] * av - a[0] * bv - av.cross(bv);
}

/// Value, first and second time derivative of one channel at each sample.
struct KnotData {
  std::vector<double> value, d1, d2;
};

/// Cubic smoothing spline of Reinsch (Numer. Math. 10, 1967, 177-183) in the penalised form of
/// Green & Silverman, "Nonparametric Regression and Generalized Linear Models" (1994), sec. 2.3:
/// f minimises  sum_i (y_i - f(t_i))^2 + lambda int f''(t)^2 dt  and is a natural cubic spline
/// with knots t_i. With h_i = t_{i+1} - t_i, Q (n x n-2) and R (n-2 x n-2) are banded:
///   Q(j-1, j) = 1/h_{j-1},  Q(j, j) = -1/h_{j-1} - 1/h_j,  Q(j+1, j) = 1/h_j,
///   R(j, j) = (h_{j-1} + h_j)/3,  R(j, j+1) = R(j+1, j) = h_j/6      (j = interior knot),
/// and the knot values g and second derivatives gamma (zero at both ends) solve
///   (R + lambda Q^T Q) gamma = Q^T y,   g = y - lambda Q gamma.
/// lambda = 0 gives g = y: the interpolating natural cubic spline. lambda has units s^3
/// whatever the units of y, so one value serves positions and quaternions alike.
class SmoothingSpline {
 public:
  SmoothingSpline(const std::vector<double>& t, double lambda)
      : t_(t), lambda_(lambda), n_(t.size()), m_(n_ - 2) {
    if (m_ == 0) return;  // two knots: the spline is the straight line through them
    std::vector<Eigen::Triplet<double>> qt, rt;
    for (std::size_t c = 0; c < m_; ++c) {
      const std::size_t j = c + 1;  // interior knot
      const double hl = t[j] - t[j - 1], hr = t[j + 1] - t[j];
      const auto ci = static_cast<Eigen::Index>(c);
      qt.emplace_back(static_cast<Eigen::Index>(j - 1), ci, 1.0 / hl);
      qt.emplace_back(static_cast<Eigen::Index>(j), ci, -1.0 / hl - 1.0 / hr);
      qt.emplace_back(static_cast<Eigen::Index>(j + 1), ci, 1.0 / hr);
      rt.emplace_back(ci, ci, (hl + hr) / 3.0);
      if (c + 1 < m_) {
        rt.emplace_back(ci, ci + 1, hr / 6.0);
        rt.emplace_back(ci + 1, ci, hr / 6.0);
      }
    }
    Q_.resize(static_cast<Eigen::Index>(n_), static_cast<Eigen::Index>(m_));
    Q_.setFromTriplets(qt.begin(), qt.end());
    Eigen::SparseMatrix<double> A(static_cast<Eigen::Index>(m_), static_cast<Eigen::Index>(m_));
    A.setFromTriplets(rt.begin(), rt.end());
    if (lambda_ > 0.0) A += lambda_ * Eigen::SparseMatrix<double>(Q_.transpose() * Q_);
    solver_.compute(A);  // symmetric positive definite and pentadiagonal
  }

  bool ok() const { return m_ == 0 || solver_.info() == Eigen::Success; }

  KnotData fit(const std::vector<double>& y) const {
    KnotData k;
    k.value = y;
    k.d2.assign(n_, 0.0);
    if (m_ > 0) {
      const Eigen::Map<const Eigen::VectorXd> yv(y.data(), static_cast<Eigen::Index>(n_));
      const Eigen::VectorXd gamma = solver_.solve(Q_.transpose() * yv);
      const Eigen::VectorXd g = yv - lambda_ * (Q_ * gamma);
      for (std::size_t i = 0; i < n_; ++i) k.value[i] = g[static_cast<Eigen::Index>(i)];
      for (std::size_t c = 0; c < m_; ++c) k.d2[c + 1] = gamma[static_cast<Eigen::Index>(c)];
    }
    // Slopes of the cubic on [t_i, t_{i+1}] at its ends (Green & Silverman eq. 2.5 differentiated):
    //   f'(t_i+) = (g_{i+1} - g_i)/h_i - h_i (2 gamma_i + gamma_{i+1})/6,
    //   f'(t_{i+1}-) = (g_{i+1} - g_i)/h_i + h_i (gamma_i + 2 gamma_{i+1})/6.
    k.d1.resize(n_);
    for (std::size_t i = 0; i + 1 < n_; ++i) {
      const double h = t_[i + 1] - t_[i];
      k.d1[i] = (k.value[i + 1] - k.value[i]) / h - h * (2.0 * k.d2[i] + k.d2[i + 1]) / 6.0;
    }
    const std::size_t l = n_ - 1;
    const double h = t_[l] - t_[l - 1];
    k.d1[l] = (k.value[l] - k.value[l - 1]) / h + h * (k.d2[l - 1] + 2.0 * k.d2[l]) / 6.0;
    return k;
  }

 private:
  const std::vector<double>& t_;
  double lambda_;
  std::size_t n_, m_;
  Eigen::SparseMatrix<double> Q_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
};

class CsvTrajectory final : public Trajectory {
 public:
  CsvTrajectory(std::vector<double> t, const std::array<KnotData, kChannels>& knots,
                std::string description)
      : t_(std::move(t)), desc_(std::move(description)) {
    const std::size_t n = t_.size();
    coef_.resize((n - 1) * kChannels * kCoeffs);
    // Quintic Hermite piece on [t_i, t_i + h] in tau = t - t_i, matching value y, slope v and
    // curvature a at both ends. Where the knot data come from a cubic spline, the quintic is
    // that cubic (the interpolant of degree <= 5 is unique), so one evaluator serves both cases.
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const double h = t_[i + 1] - t_[i];
      for (int ch = 0; ch < kChannels; ++ch) {
        const KnotData& k = knots[static_cast<std::size_t>(ch)];
        const double y0 = k.value[i], y1 = k.value[i + 1], v0 = k.d1[i], v1 = k.d1[i + 1];
        const double a0 = k.d2[i], a1 = k.d2[i + 1];
        const double dy = y1 - y0;
        double* c = &coef_[(i * kChannels + static_cast<std::size_t>(ch)) * kCoeffs];
        c[0] = y0;
        c[1] = v0;
        c[2] = 0.5 * a0;
        c[3] =
            (20.0 * dy - (8.0 * v1 + 12.0 * v0) * h - (3.0 * a0 - a1) * h * h) / (2.0 * h * h * h);
        c[4] = (-30.0 * dy + (14.0 * v1 + 16.0 * v0) * h + (3.0 * a0 - 2.0 * a1) * h * h) /
               (2.0 * h * h * h * h);
        c[5] = (12.0 * dy - 6.0 * (v1 + v0) * h - (a0 - a1) * h * h) / (2.0 * h * h * h * h * h);
        for (int j = 0; j < kCoeffs && bad_piece_ < 0; ++j)
          if (!std::isfinite(c[j])) {
            bad_piece_ = static_cast<long>(i);
            bad_channel_ = ch;
          }
      }
    }
    first_ = end_pose(knots, 0);
    last_ = end_pose(knots, n - 1);
  }

  /// False when finite samples overflowed the pieces (a coordinate of 1e308, a step of 1e-70 s).
  bool finite() const {
    return std::all_of(coef_.begin(), coef_.end(), [](double c) { return std::isfinite(c); }) &&
           first_.p_world.allFinite() && first_.R_world_platform.allFinite() &&
           last_.p_world.allFinite() && last_.R_world_platform.allFinite();
  }

  void evaluate(double t_s, Reference& out) const override {
    if (!(t_s >= t_.front()) || t_s > t_.back()) {  // outside (or NaN): hold the end at rest
      out.pose = (t_s > t_.back()) ? last_ : first_;
      out.twist.setZero();
      out.accel.setZero();
      return;
    }
    // Piece i with t_i <= t_s < t_{i+1}; the last piece also covers t_s = t_{n-1}.
    const auto it = std::upper_bound(t_.begin(), t_.end(), t_s);
    const std::size_t i = std::min(static_cast<std::size_t>(it - t_.begin()), t_.size() - 1) - 1;
    const double tau = t_s - t_[i];
    double y[kChannels], yd[kChannels], ydd[kChannels];
    for (int ch = 0; ch < kChannels; ++ch) {
      // Horner's scheme for p, p' and p''/2.
      const double* c = &coef_[(i * kChannels + static_cast<std::size_t>(ch)) * kCoeffs];
      double p = c[kCoeffs - 1], dp = 0.0, hp = 0.0;
      for (int j = kCoeffs - 2; j >= 0; --j) {
        hp = hp * tau + dp;
        dp = dp * tau + p;
        p = p * tau + c[j];
      }
      y[ch] = p;
      yd[ch] = dp;
      ydd[ch] = 2.0 * hp;
    }
    out.pose.p_world = Vec3(y[0], y[1], y[2]);
    out.twist.head<3>() = Vec3(yd[0], yd[1], yd[2]);
    out.accel.head<3>() = Vec3(ydd[0], ydd[1], ydd[2]);

    // Rotation of the normalised spline q; the spline q itself need not be unit between knots.
    // For q = |q| n (n unit): vec(qdot q^*) = |q|^2 vec(ndot n^*), so omega = 2 vec(ndot n^*) =
    // 2 vec(qdot q^*) / |q|^2 (world frame). Differentiating omega |q|^2 = 2 vec(qdot q^*), with
    // qdot qdot^* real, gives omega_dot = (2 vec(qddot q^*) - 2 (q . qdot) omega) / |q|^2.
    const Eigen::Vector4d q(y[3], y[4], y[5], y[6]);
    const Eigen::Vector4d qd(yd[3], yd[4], yd[5], yd[6]);
    const Eigen::Vector4d qdd(ydd[3], ydd[4], ydd[5], ydd[6]);
    const double q2 = q.squaredNorm();
    out.pose.R_world_platform = Quat(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    const Vec3 omega = 2.0 * vec_mul_conj(qd, q) / q2;
    out.twist.tail<3>() = omega;
    out.accel.tail<3>() = (2.0 * vec_mul_conj(qdd, q) - 2.0 * q.dot(qd) * omega) / q2;
  }

  double duration_s() const override { return t_.back(); }
  /// The first piece whose polynomial overflowed (huge finite samples), or -1; its channel.
  long bad_piece() const { return bad_piece_; }
  int bad_channel() const { return bad_channel_; }
  std::string describe() const override { return desc_; }
  std::vector<double> waypoint_times_s() const override { return t_; }

 private:
  static Pose end_pose(const std::array<KnotData, kChannels>& k, std::size_t i) {
    Pose p;
    p.p_world = Vec3(k[0].value[i], k[1].value[i], k[2].value[i]);
    p.R_world_platform = Quat(k[3].value[i], k[4].value[i], k[5].value[i], k[6].value[i])
                             .normalized()
                             .toRotationMatrix();
    return p;
  }

  std::vector<double> t_;
  std::vector<double> coef_;  // [piece][channel][power], (n - 1) * 7 * 6
  Pose first_, last_;
  std::string desc_;
  long bad_piece_ = -1;
  int bad_channel_ = 0;
};

[[noreturn]] void csv_fail(const std::string& path, const std::string& msg) {
  throw ConfigError(path + ": " + msg);
}

// The header row: the file column of each known name, and which derivative groups are given.
struct CsvHeader {
  std::array<int, kNumNames> col;  // file column of each known name, or -1
  std::size_t num_cols = 0;
  bool has_vel = false, has_acc = false;
};

// Reads up to and including the header row (row counts every line read).
CsvHeader read_header(std::istream& in, const std::string& path, double smoothing_s3, long& row) {
  CsvHeader h;
  h.col.fill(-1);
  std::string line;
  bool have_header = false;
  while (!have_header && std::getline(in, line)) {
    ++row;
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    const std::vector<std::string> names = split_csv(s);
    h.num_cols = names.size();
    for (std::size_t c = 0; c < names.size(); ++c) {
      const auto it = std::find(kNames.begin(), kNames.end(), names[c]);
      if (it == kNames.end())
        csv_fail(path, "row " + std::to_string(row) + ": unknown column \"" + names[c] +
                           "\" (known: " + name_list(0, kNumNames) + ")");
      const auto k = static_cast<std::size_t>(it - kNames.begin());
      if (h.col[k] >= 0)
        csv_fail(path, "row " + std::to_string(row) + ": duplicate column \"" + names[c] + "\"");
      h.col[k] = static_cast<int>(c);
    }
    have_header = true;
  }
  if (!have_header) csv_fail(path, "no header row (expected columns " + name_list(0, 8) + ")");
  {
    std::string missing;
    for (int k = 0; k < 8; ++k)
      if (h.col[static_cast<std::size_t>(k)] < 0)
        missing += (missing.empty() ? "" : ", ") + std::string(kNames[static_cast<std::size_t>(k)]);
    if (!missing.empty())
      csv_fail(path, "missing columns: " + missing + " (required: " + name_list(0, 8) + ")");
  }
  const auto group_present = [&](int first, const char* what) {
    std::string missing;
    int present = 0;
    for (int k = first; k < first + 6; ++k) {
      if (h.col[static_cast<std::size_t>(k)] >= 0)
        ++present;
      else
        missing += (missing.empty() ? "" : ", ") + std::string(kNames[static_cast<std::size_t>(k)]);
    }
    if (present != 0 && present != 6)
      csv_fail(path, std::string(what) + " columns must be all of " + name_list(first, 6) +
                         " or none; missing: " + missing);
    return present == 6;
  };
  h.has_vel = group_present(kVelFirst, "velocity");
  h.has_acc = group_present(kAccFirst, "acceleration");
  if (h.has_vel && h.has_acc && smoothing_s3 > 0.0)
    csv_fail(path, "smoothing_s3 = " + fmt(smoothing_s3) +
                       " has no effect: the file gives all derivative columns, which are "
                       "interpolated exactly");
  return h;
}

// The data rows, one column per known name (empty if absent), and each sample's file row.
struct CsvSamples {
  std::array<std::vector<double>, kNumNames> data;
  std::vector<long> row_of;  // file row of each sample, for errors found later
};

// One field: a finite number (from_chars, with one optional leading '+').
double parse_field(const std::string& path, const std::string& where, std::size_t k,
                   const std::string& f) {
  const char* b = f.data();
  const char* e = f.data() + f.size();
  // from_chars takes no leading '+'; skip one, but "+-0.05" is no number.
  const bool plus = b != e && *b == '+';
  if (plus) ++b;
  double v = 0.0;
  const auto r = std::from_chars(b, e, v);
  if (f.empty() || (plus && b != e && *b == '-') || r.ec != std::errc() || r.ptr != e)
    csv_fail(path, where + kNames[k] + ": expected a number, got \"" + f + "\"");
  if (!std::isfinite(v)) csv_fail(path, where + kNames[k] + ": expected a finite number, got " + f);
  return v;
}

CsvSamples read_rows(std::istream& in, const std::string& path, const CsvHeader& h, long row) {
  CsvSamples out;
  std::array<std::vector<double>, kNumNames>& data = out.data;
  std::string line;
  while (std::getline(in, line)) {
    ++row;
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    const std::string where = "row " + std::to_string(row) + ": ";
    const std::vector<std::string> fields = split_csv(s);
    if (fields.size() != h.num_cols)
      csv_fail(path, where + "expected " + std::to_string(h.num_cols) + " values, got " +
                         std::to_string(fields.size()));
    for (std::size_t k = 0; k < kNumNames; ++k) {
      if (h.col[k] < 0) continue;
      data[k].push_back(parse_field(path, where, k, fields[static_cast<std::size_t>(h.col[k])]));
    }
    out.row_of.push_back(row);
    const std::vector<double>& t = data[0];
    const std::size_t i = t.size() - 1;
    // The run starts at t = 0 and ends at the last time: a path before 0 is never followed.
    if (i == 0 && !(t[0] >= 0.0))
      csv_fail(path, where + "t: expected the first time >= 0 s (a run starts at t = 0), got " +
                         fmt(t[0]));
    if (i > 0 && !(t[i] > t[i - 1]))
      csv_fail(path,
               where + "t: times must increase, got " + fmt(t[i]) + " after " + fmt(t[i - 1]));
    const double qn = std::sqrt(data[4][i] * data[4][i] + data[5][i] * data[5][i] +
                                data[6][i] * data[6][i] + data[7][i] * data[7][i]);
    if (!(std::abs(qn - 1.0) <= kUnitQuatTol)) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.10g", qn);
      csv_fail(path,
               where +
                   "qw, qx, qy, qz: expected a unit quaternion (norm within 1e-6 of 1), got norm " +
                   buf);
    }
  }
  const std::size_t n = data[0].size();
  if (n < 2) csv_fail(path, "expected at least 2 data rows, got " + std::to_string(n));
  return out;
}

// The knot values of the 7 channels, and their derivatives from the smoothing spline where the
// file gives no derivative group at all, or for the group it lacks.
std::array<KnotData, kChannels> spline_knots(const std::string& path, const CsvSamples& cs,
                                             const std::vector<Eigen::Vector4d>& q,
                                             const CsvHeader& h, double smoothing_s3) {
  const std::vector<double>& t = cs.data[0];
  const std::size_t n = t.size();
  std::array<KnotData, kChannels> knots;
  for (int ch = 0; ch < kChannels; ++ch) {
    auto& k = knots[static_cast<std::size_t>(ch)];
    k.value.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      k.value[i] = ch < 3 ? cs.data[static_cast<std::size_t>(ch) + 1][i] : q[i][ch - 3];
    k.d1.assign(n, 0.0);
    k.d2.assign(n, 0.0);
  }
  if (!(h.has_vel && h.has_acc)) {
    const SmoothingSpline spline(t, smoothing_s3);
    if (!spline.ok()) csv_fail(path, "smoothing spline: the linear system could not be factorised");
    for (int ch = 0; ch < kChannels; ++ch) {
      auto& k = knots[static_cast<std::size_t>(ch)];
      KnotData fitted = spline.fit(k.value);
      if (!h.has_vel && !h.has_acc) {
        k = std::move(fitted);  // the spline itself (smoothed values)
      } else {
        // Samples and the given group are kept exactly; only the missing group comes from the
        // spline at the knots.
        k.d1 = std::move(fitted.d1);
        k.d2 = std::move(fitted.d2);
      }
    }
  }
  return knots;
}

// The given derivative groups into the knots: the translation's as they are, the rotation's as
// quaternion rates.
void apply_given_derivatives(const CsvSamples& cs, const std::vector<Eigen::Vector4d>& q,
                             const CsvHeader& h, std::array<KnotData, kChannels>& knots) {
  const std::array<std::vector<double>, kNumNames>& data = cs.data;
  const bool has_vel = h.has_vel, has_acc = h.has_acc;
  for (std::size_t i = 0; i < q.size(); ++i) {
    // World-frame twist to quaternion rates: qdot = 1/2 (0, omega) q, and
    // qddot = 1/2 (0, alpha) q + 1/2 (0, omega) qdot.
    Eigen::Vector4d qd(knots[3].d1[i], knots[4].d1[i], knots[5].d1[i], knots[6].d1[i]);
    Vec3 omega = Vec3::Zero();
    if (has_vel) {
      for (int a = 0; a < 3; ++a)
        knots[static_cast<std::size_t>(a)].d1[i] = data[static_cast<std::size_t>(kVelFirst + a)][i];
      omega = Vec3(data[kVelFirst + 3][i], data[kVelFirst + 4][i], data[kVelFirst + 5][i]);
      qd = 0.5 * qmul(pure(omega), q[i]);
      for (int a = 0; a < 4; ++a) knots[static_cast<std::size_t>(3 + a)].d1[i] = qd[a];
    }
    if (has_acc) {
      for (int a = 0; a < 3; ++a)
        knots[static_cast<std::size_t>(a)].d2[i] = data[static_cast<std::size_t>(kAccFirst + a)][i];
      if (!has_vel) {
        // omega from the spline's qdot, then qdot made tangent to |q| = 1 (qdot = 1/2 omega q)
        // so that evaluate() returns the given alpha exactly at the samples.
        omega = 2.0 * vec_mul_conj(qd, q[i]);
        qd = 0.5 * qmul(pure(omega), q[i]);
        for (int a = 0; a < 4; ++a) knots[static_cast<std::size_t>(3 + a)].d1[i] = qd[a];
      }
      const Vec3 alpha(data[kAccFirst + 3][i], data[kAccFirst + 4][i], data[kAccFirst + 5][i]);
      const Eigen::Vector4d qdd = 0.5 * qmul(pure(alpha), q[i]) + 0.5 * qmul(pure(omega), qd);
      for (int a = 0; a < 4; ++a) knots[static_cast<std::size_t>(3 + a)].d2[i] = qdd[a];
    }
  }
}

std::string describe_csv(const std::string& path, const std::vector<double>& t, const CsvHeader& h,
                         double smoothing_s3) {
  std::string desc = "csv(" + path + ": " + std::to_string(t.size()) + " samples, t in [" +
                     fmt(t.front()) + ", " + fmt(t.back()) + "] s, ";
  if (h.has_vel && h.has_acc)
    desc += "velocity and acceleration given)";
  else
    desc += std::string(h.has_vel ? "velocity given, " : "") +
            (h.has_acc ? "acceleration given, " : "") +
            "smoothing spline lambda = " + fmt(smoothing_s3) + " s^3)";
  return desc;
}

}  // namespace

std::unique_ptr<Trajectory> load_csv_trajectory(const std::string& path, double smoothing_s3) {
  if (!(std::isfinite(smoothing_s3) && smoothing_s3 >= 0.0))
    csv_fail(path, "smoothing_s3: expected a finite number >= 0, got " + fmt(smoothing_s3));
  check_input_file(path, kMaxCsvFileBytes);  // a FIFO or /dev/zero would never end
  std::ifstream in(path);
  if (!in) csv_fail(path, "cannot open file");
  long row = 0;
  const CsvHeader h = read_header(in, path, smoothing_s3, row);
  const CsvSamples cs = read_rows(in, path, h, row);
  const std::vector<double>& t = cs.data[0];
  const std::size_t n = t.size();

  // Quaternions: normalise, then make the sign continuous (q and -q are the same rotation, but
  // a spline through a sign flip would pass near zero).
  std::vector<Eigen::Vector4d> q(n);
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = Eigen::Vector4d(cs.data[4][i], cs.data[5][i], cs.data[6][i], cs.data[7][i]).normalized();
    if (i > 0 && q[i].dot(q[i - 1]) < 0.0) q[i] = -q[i];
  }
  std::array<KnotData, kChannels> knots = spline_knots(path, cs, q, h, smoothing_s3);
  if (h.has_vel || h.has_acc) apply_given_derivatives(cs, q, h, knots);

  auto traj = std::make_unique<CsvTrajectory>(t, knots, describe_csv(path, t, h, smoothing_s3));
  if (traj->bad_piece() >= 0) {
    // Finite samples so large that the interpolant overflows: name the rows it came from.
    const auto i = static_cast<std::size_t>(traj->bad_piece());
    static constexpr std::array<const char*, kChannels> kChannelNames = {"x",  "y",  "z", "qw",
                                                                         "qx", "qy", "qz"};
    csv_fail(path, "rows " + std::to_string(cs.row_of[i]) + " and " +
                       std::to_string(cs.row_of[i + 1]) + ": " +
                       kChannelNames[static_cast<std::size_t>(traj->bad_channel())] +
                       ": the interpolating polynomial between t = " + fmt(t[i]) + " and " +
                       fmt(t[i + 1]) + " s is not finite (values or rates too large)");
  }
  // A backstop for anything else that overflows (the end poses, a step that underflows to 0).
  if (!traj->finite()) csv_fail(path, "the samples are too large: the interpolation overflows");
  return traj;
}

}  // namespace cdpr
