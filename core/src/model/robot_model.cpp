#include "cdpr/model/robot_model.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

#include "cdpr/kinematics/pulley.hpp"

namespace cdpr {
namespace {

[[noreturn]] void bad(const std::string& source, const std::string& field, const std::string& msg) {
  throw ConfigError(name_cables(source + ": " + field + ": " + msg));
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

bool finite3(const Vec3& v) { return v.allFinite(); }

// The cable count: frame and platform anchors agree, and 7 <= m <= kMaxCables.
int checked_cable_count(const RobotParams& p, const std::string& source) {
  const std::size_t m = p.frame_anchors_m.size();
  if (p.platform_anchors_m.size() != m)
    bad(source, "cables", "frame and platform anchor counts differ");
  if (m < 7)
    bad(source, "cables",
        "expected at least 7 cables (6 DOF plus one for tension), got " + std::to_string(m));
  if (m > static_cast<std::size_t>(kMaxCables))
    bad(source, "cables",
        "expected at most " + std::to_string(kMaxCables) + " cables, got " + std::to_string(m));
  return static_cast<int>(m);
}

// Mass, inertia (a rigid body's), centre of mass and the frame and platform sizes.
void check_platform(const RobotParams& p, const std::string& source) {
  if (!std::isfinite(p.mass_kg)) bad(source, "platform.mass_kg", "expected a finite number");
  if (!(p.mass_kg > 0.0))
    bad(source, "platform.mass_kg", "expected a positive mass, got " + num(p.mass_kg));
  if (!p.inertia_kg_m2.allFinite())
    bad(source, "platform.inertia_kg_m2", "expected finite numbers");
  if ((p.inertia_kg_m2 - p.inertia_kg_m2.transpose()).cwiseAbs().maxCoeff() >
      1e-12 * p.inertia_kg_m2.cwiseAbs().maxCoeff())
    bad(source, "platform.inertia_kg_m2", "expected a symmetric matrix");
  {
    Eigen::SelfAdjointEigenSolver<Mat3> es(p.inertia_kg_m2);
    const Vec3 ev = es.eigenvalues();  // ascending
    if (!(ev[0] > 0.0))
      bad(source, "platform.inertia_kg_m2",
          "expected a positive definite matrix, smallest eigenvalue is " + num(ev[0]));
    // A rigid body's principal moments obey the triangle inequality I1 + I2 >= I3.
    if (ev[0] + ev[1] < ev[2] * (1.0 - 1e-9))
      bad(source, "platform.inertia_kg_m2",
          "principal moments " + num(ev[0]) + ", " + num(ev[1]) + ", " + num(ev[2]) +
              " violate the triangle inequality I1 + I2 >= I3 of a rigid body");
  }
  if (!finite3(p.com_platform_m)) bad(source, "platform.com_m", "expected finite numbers");
  if (!finite3(p.frame_half_extent_m) || !(p.frame_half_extent_m.minCoeff() > 0.0))
    bad(source, "frame", "expected positive finite half sizes");
  if (!std::isfinite(p.platform_half_size_m) || !(p.platform_half_size_m > 0.0))
    bad(source, "platform.half_size_m", "expected a positive number");
}

// The robot-wide cable properties (density, tension and length limits, diameter), gravity, the
// drive's parameters and the per-cable limits' count.
void check_cables_and_gravity(const RobotParams& p, const std::string& source) {
  if (!std::isfinite(p.cable_density_kg_per_m) || p.cable_density_kg_per_m < 0.0)
    bad(source, "cable_density_kg_per_m",
        "expected a finite number >= 0, got " + num(p.cable_density_kg_per_m));
  if (!std::isfinite(p.t_min_N)) bad(source, "tension_N.min", "expected a finite number");
  if (!std::isfinite(p.t_max_N)) bad(source, "tension_N.max", "expected a finite number");
  if (p.t_min_N < 0.0)
    bad(source, "tension_N.min", "expected a tension >= 0 N, got " + num(p.t_min_N));
  if (!(p.t_min_N < p.t_max_N))
    bad(source, "tension_N",
        "expected min < max, got min " + num(p.t_min_N) + " and max " + num(p.t_max_N));
  if (!std::isfinite(p.length_min_m) || p.length_min_m < 0.0)
    bad(source, "length_m.min", "expected a finite length >= 0 m, got " + num(p.length_min_m));
  if (std::isnan(p.length_max_m) || !(p.length_max_m > p.length_min_m))
    bad(source, "length_m",
        "expected min < max, got min " + num(p.length_min_m) + " and max " + num(p.length_max_m));
  if (!std::isfinite(p.cable_diameter_m) || !(p.cable_diameter_m > 0.0))
    bad(source, "cable_diameter_m",
        "expected a finite diameter > 0 m, got " + num(p.cable_diameter_m));
  if (!finite3(p.gravity_m_s2)) bad(source, "gravity_m_s2", "expected finite numbers");
  for (const std::string& why : {check_elasticity(p.elasticity), check_winch(p.winch)})
    if (!why.empty()) {
      const std::size_t colon = why.find(": ");
      bad(source, why.substr(0, colon), why.substr(colon + 2));
    }
  if (!finite3(p.mass_kg * p.gravity_m_s2))  // derived: the weight enters every wrench
    bad(source, "platform.mass_kg",
        "the weight mass x gravity is not finite (mass " + num(p.mass_kg) + " kg)");

  const std::size_t m = p.frame_anchors_m.size();
  if (!p.cable_limits.empty() && p.cable_limits.size() != m)
    bad(source, "cables",
        "expected per-cable limits for none or all " + std::to_string(m) + " cables, got " +
            std::to_string(p.cable_limits.size()));
}

// Cable i's own limits over the robot's: its tension bounds, length range and diameter.
void apply_cable_limits(const CableLimits& c, const std::string& source, const std::string& where,
                        int i, TensionBounds& bounds, VecM& len_min, VecM& len_max,
                        VecM& diameter) {
  if (c.t_min_N) {
    if (!std::isfinite(*c.t_min_N) || *c.t_min_N < 0.0)
      bad(source, where + ".tension_N.min",
          "expected a finite tension >= 0 N, got " + num(*c.t_min_N));
    bounds.lo[i] = *c.t_min_N;
  }
  if (c.t_max_N) {
    if (!std::isfinite(*c.t_max_N))
      bad(source, where + ".tension_N.max", "expected a finite tension, got " + num(*c.t_max_N));
    bounds.hi[i] = *c.t_max_N;
  }
  if (!(bounds.lo[i] < bounds.hi[i]))
    bad(source, where + ".tension_N",
        "expected min < max (a missing one is the robot's tension_N), got min " +
            num(bounds.lo[i]) + " and max " + num(bounds.hi[i]));
  if (c.length_min_m) {
    if (!std::isfinite(*c.length_min_m) || *c.length_min_m < 0.0)
      bad(source, where + ".length_m.min",
          "expected a finite length >= 0 m, got " + num(*c.length_min_m));
    len_min[i] = *c.length_min_m;
  }
  if (c.length_max_m) {
    if (std::isnan(*c.length_max_m) || !(*c.length_max_m > 0.0))
      bad(source, where + ".length_m.max", "expected a length > 0 m, got " + num(*c.length_max_m));
    len_max[i] = *c.length_max_m;
  }
  if (!(len_min[i] < len_max[i]))
    bad(source, where + ".length_m",
        "expected min < max (a missing one is the robot's length_m), got min " + num(len_min[i]) +
            " and max " + num(len_max[i]));
  if (c.diameter_m) {
    if (!std::isfinite(*c.diameter_m) || !(*c.diameter_m > 0.0))
      bad(source, where + ".diameter_m",
          "expected a finite diameter > 0 m, got " + num(*c.diameter_m));
    diameter[i] = *c.diameter_m;
  }
}

// The unit vector along `v`, scaled first so that no square overflows or underflows (zero or
// non-finite when `v` has no direction).
Vec3 pulley_direction(const Vec3& v) {
  const double big = v.cwiseAbs().maxCoeff();
  if (!(big > 0.0) || !std::isfinite(big)) return Vec3::Zero();
  const Vec3 s = v / big;
  return s / s.norm();
}

// A pulley's radius and axis, and that the platform anchor b lies outside the pulley circle at
// home (frame anchor a), or no tangent exists.
void check_pulley(const PulleyParams& q, const Vec3& a, const Vec3& b, const std::string& source,
                  const std::string& where) {
  if (!std::isfinite(q.radius_m) || q.radius_m < 0.0)
    bad(source, where + ".radius_m", "expected a finite radius >= 0 m, got " + num(q.radius_m));
  // The direction is checked after normalising, with a norm that does not overflow: [1e308,
  // 1e308, 0] has a norm of inf and normalized() would give [0, 0, 0].
  const Vec3 z = pulley_direction(q.axis);
  if (!finite3(q.axis) || !z.allFinite() || !(std::abs(z.norm() - 1.0) < 1e-9))
    bad(source, where + ".axis",
        "expected a finite non-zero direction, got [" + num(q.axis.x()) + ", " + num(q.axis.y()) +
            ", " + num(q.axis.z()) + "]");
  const Vec3 d = b - a;
  const double h = z.dot(d), rho = (d - h * z).norm();
  if (std::hypot(rho - q.radius_m, h) <= q.radius_m)
    bad(source, where + ".radius_m",
        "the platform anchor lies within the pulley at the home pose (radius " + num(q.radius_m) +
            " m)");
}

// Shared anchors are allowed (IPAnema 1 pairs two cables on each platform anchor; a frame
// anchor may feed two cables). Two cables with both anchors equal are one cable listed twice,
// far more likely a typing error than a doubled cable: refused.
void check_distinct_cables(const RobotModel& r, const std::string& source) {
  constexpr double kCoincident_m = 1e-9;
  const Mat3M& a = r.frame_anchors();
  const Mat3M& b = r.platform_anchors();
  for (int i = 0; i < r.num_cables(); ++i) {
    for (int j = 0; j < i; ++j) {
      if ((a.col(i) - a.col(j)).norm() < kCoincident_m &&
          (b.col(i) - b.col(j)).norm() < kCoincident_m)
        bad(source, "cables[" + std::to_string(i) + "]",
            "duplicates cables[" + std::to_string(j) +
                "]: the same frame_anchor_m and platform_anchor_m");
    }
    if ((b.col(i) - a.col(i)).norm() < kCoincident_m)
      bad(source, "cables[" + std::to_string(i) + "]",
          "frame and platform anchors coincide at the home pose (zero cable length)");
  }
}

// One twist of the platform in words: its dominant components, the translation part in metres
// and the rotation part scaled by `length_m` (so a rotation counts by how far it moves a point
// that far from the centre). Components of at least a quarter of the largest are named, largest
// first: "rotation about z", "a mix of translation along x and rotation about y".
std::string twist_in_words(const Vec6& u, double length_m) {
  static const char* const kNames[6] = {"translation along x", "translation along y",
                                        "translation along z", "rotation about x",
                                        "rotation about y",    "rotation about z"};
  Vec6 w = u.cwiseAbs();
  w.tail<3>() *= length_m;
  std::vector<int> order;
  for (int j = 0; j < 6; ++j)
    if (w[j] >= 0.25 * w.maxCoeff()) order.push_back(j);
  std::sort(order.begin(), order.end(), [&](int x, int y) { return w[x] > w[y]; });
  if (order.size() == 1) return kNames[order[0]];
  std::string s = "a mix of ";
  for (std::size_t k = 0; k < order.size(); ++k)
    s += std::string(k == 0 ? "" : k + 1 == order.size() ? " and " : ", ") + kNames[order[k]];
  return s;
}

}  // namespace

std::string lost_motions_in_words(const MatM6& J, double length_m) {
  // Weighted twist coordinates (v, L w): J' = J diag(1, 1, 1, 1/L, 1/L, 1/L).
  MatM6 Jw = J;
  Jw.rightCols<3>() /= length_m;
  const Eigen::JacobiSVD<MatM6> svd(Jw, Eigen::ComputeFullV);
  const auto sv = svd.singularValues();
  int k = 0;  // the null space's dimension: the singular values at the smallest's scale
  for (int i = 0; i < 6; ++i)
    if (sv[i] <= std::max(1e-6 * sv[0], sv[5])) ++k;
  if (k == 0) return "";
  // P: the projector onto the null space. Greedily take, k times, the unit twist of the space
  // nearest one axis (the axis with the largest projection), so that each lost motion is as
  // pure as the space allows, and remove it.
  const Eigen::Matrix<double, 6, Eigen::Dynamic> N = svd.matrixV().rightCols(k);
  Eigen::Matrix<double, 6, 6> P = N * N.transpose();
  std::vector<std::pair<int, std::string>> parts;  // (axis, words), listed in axis order
  for (int n = 0; n < k; ++n) {
    int best = 0;
    for (int j = 1; j < 6; ++j)
      if (P.col(j).norm() > P.col(best).norm()) best = j;
    const Vec6 u = P.col(best).normalized();
    P -= u * u.transpose();
    Vec6 twist = u;  // back to (v, w)
    twist.tail<3>() /= length_m;
    int axis = 0;
    u.cwiseAbs().maxCoeff(&axis);
    parts.emplace_back(axis, twist_in_words(twist, length_m));
  }
  std::sort(parts.begin(), parts.end());
  parts.erase(std::unique(parts.begin(), parts.end(),
                          [](const auto& x, const auto& y) { return x.second == y.second; }),
              parts.end());
  std::string s = "the cables cannot resist ";
  for (std::size_t i = 0; i < parts.size(); ++i)
    s += std::string(i == 0 ? "" : i + 1 == parts.size() ? " or " : ", ") + parts[i].second;
  return s;
}

namespace {

// The Jacobian at the home pose (p = 0, R = I), paper eq. 5, must have rank 6, or the cables
// cannot produce an arbitrary wrench anywhere near home. The error names the motions of the
// Jacobian's null space, which no cable length change resists.
void check_home_rank(const RobotModel& r, const std::string& source) {
  const int m = r.num_cables();
  const Mat3M& a = r.frame_anchors();
  const Mat3M& b = r.platform_anchors();
  MatM6 J(m, 6);
  for (int i = 0; i < m; ++i) {
    const Vec3 l = b.col(i) - a.col(i);
    Vec3 s = l.normalized();
    if (r.has_pulley(i))  // the free segment's direction (docs/MODEL.md §Pulleys)
      s = pulley_geometry<double>(b.col(i), a.col(i), r.pulley_axes().col(i), r.pulley_radii()[i])
              .u;
    J.row(i).head<3>() = s.transpose();
    J.row(i).tail<3>() = b.col(i).cross(s).transpose();
  }
  Eigen::JacobiSVD<MatM6> svd(J);
  const auto sv = svd.singularValues();
  if (!(sv[5] > 1e-9 * sv[0]))
    bad(source, "cables",
        "the layout's Jacobian is rank-deficient at the home pose (smallest singular value " +
            num(sv[5]) + ", largest " + num(sv[0]) +
            "): " + lost_motions_in_words(J, r.params().platform_half_size_m));
}

}  // namespace

RobotModel::RobotModel(RobotParams params, const std::string& source) : params_(std::move(params)) {
  const auto& p = params_;
  m_ = checked_cable_count(p, source);
  const auto m = static_cast<std::size_t>(m_);
  check_platform(p, source);
  check_cables_and_gravity(p, source);

  a_.resize(3, m_);
  b_.resize(3, m_);
  bounds_ = TensionBounds::uniform(m_, p.t_min_N, p.t_max_N);
  len_min_.setConstant(m_, p.length_min_m);
  len_max_.setConstant(m_, p.length_max_m);
  diameter_.setConstant(m_, p.cable_diameter_m);
  for (int i = 0; i < m_; ++i) {
    const std::string where = "cables[" + std::to_string(i) + "]";
    if (!finite3(p.frame_anchors_m[i]))
      bad(source, where + ".frame_anchor_m", "expected finite numbers");
    if (!finite3(p.platform_anchors_m[i]))
      bad(source, where + ".platform_anchor_m", "expected finite numbers");
    a_.col(i) = p.frame_anchors_m[i];
    b_.col(i) = p.platform_anchors_m[i];
    if (p.cable_limits.empty()) continue;
    apply_cable_limits(p.cable_limits[static_cast<std::size_t>(i)], source, where, i, bounds_,
                       len_min_, len_max_, diameter_);
  }
  pulley_r_.setZero(m_);
  pulley_axis_.setZero(3, m_);
  if (!p.pulleys.empty() && p.pulleys.size() != m)
    bad(source, "cables",
        "expected a pulley entry for every cable or none, got " + std::to_string(p.pulleys.size()) +
            " for " + std::to_string(m));
  for (std::size_t i = 0; i < p.pulleys.size(); ++i) {
    if (!p.pulleys[i]) continue;
    const PulleyParams& q = *p.pulleys[i];
    const int k = static_cast<int>(i);
    check_pulley(q, a_.col(k), b_.col(k), source, "cables[" + std::to_string(i) + "].pulley");
    pulley_mask_[i] = true;
    has_pulleys_ = true;
    pulley_r_[k] = q.radius_m;
    pulley_axis_.col(k) = pulley_direction(q.axis);
  }
  check_distinct_cables(*this, source);
  check_home_rank(*this, source);
}

Vec6 RobotModel::gravity_wrench(const Mat3& R_world_platform) const {
  const Vec3 f = params_.mass_kg * params_.gravity_m_s2;  // weight, at the centre of mass
  const Vec3 c = R_world_platform * params_.com_platform_m;
  Vec6 G;
  G.head<3>() = -f;
  G.tail<3>() = -c.cross(f);
  return G;
}

RobotParams default_robot_params() {
  RobotParams p;
  p.name = "KNTU CDRPM (paper Table I, docs/MODEL.md layout)";
  for (int i = 0; i < 8; ++i) {
    const Vec3 sign((i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0);
    p.frame_anchors_m.push_back(sign.cwiseProduct(p.frame_half_extent_m));
    p.platform_anchors_m.push_back(p.platform_half_size_m * sign);
  }
  return p;
}

}  // namespace cdpr
