#include "cdpr/workspace/interference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace cdpr {
namespace {

double clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }

// Below this sin^2 of the angle between two segments the interior solution of the closest-point
// problem is ill-conditioned (its s carries a relative error eps / sin^2).
constexpr double kNearParallel = 1e-6;

// The closest points of p0 + s d1 and q0 + t d2 (s, t in [0, 1]), with a = |d1|^2 > 0,
// e = |d2|^2 > 0, c = d1 . r, f = d2 . r, b = d1 . d2 for r = p0 - q0, as the clamped solution of
// the 2 x 2 normal equations (e.g. Ericson, Real-Time Collision Detection, 2005, sect. 5.1.9):
// s from the unconstrained optimum, clamped; t optimal for that s, clamped; s optimal for that t,
// clamped (which leaves s unchanged when t needed no clamping). Branch-free. For nearly parallel
// segments, where that s is ill-determined, the minimum over the square's four edges (each a
// point-segment distance) and the clamped interior point: the exact minimum up to rounding.
// The nearly parallel case of closest2, out of line (it is rare).
#if defined(__GNUC__)
__attribute__((noinline))
#endif
double
near_parallel2(const Vec3& r, const Vec3& d1, double inv_a, const Vec3& d2, double inv_e, double b,
               double c, double f, double denom, double& s, double& t) {
  const double e = 1.0 / inv_e;
  const double cand[5][2] = {{denom > 0.0 ? clamp01((b * f - c * e) / denom) : 0.0, 0.0},
                             {0.0, clamp01(f * inv_e)},
                             {1.0, clamp01((b + f) * inv_e)},
                             {clamp01(-c * inv_a), 0.0},
                             {clamp01((b - c) * inv_a), 1.0}};
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 5; ++k) {
    const double sk = cand[k][0], tk = k == 0 ? clamp01((b * sk + f) * inv_e) : cand[k][1];
    const double dk = (r + sk * d1 - tk * d2).squaredNorm();
    if (dk < best) {
      best = dk;
      s = sk;
      t = tk;
    }
  }
  return best;
}

inline double closest2(const Vec3& r, const Vec3& d1, double a, double inv_a, const Vec3& d2,
                       double e, double inv_e, double& s, double& t) {
  const double b = d1.dot(d2), c = d1.dot(r), f = d2.dot(r);
  const double denom = a * e - b * b;  // >= 0, e a sin^2 of the angle
  if (!(denom > kNearParallel * a * e))
    return near_parallel2(r, d1, inv_a, d2, inv_e, b, c, f, denom, s, t);
  const double s0 = clamp01((b * f - c * e) / denom);
  t = clamp01((b * s0 + f) * inv_e);
  s = clamp01((b * t - c) * inv_a);
  return (r + s * d1 - t * d2).squaredNorm();
}

// Squared distance of two segments, degenerate ones (points) included.
double segment_distance2(const Vec3& p0, const Vec3& d1, double a, const Vec3& q0, const Vec3& d2,
                         double e, double& s, double& t) {
  constexpr double kTiny = 1e-300;  // only an exactly degenerate segment is a point
  const Vec3 r = p0 - q0;
  if (a <= kTiny && e <= kTiny) {
    s = t = 0.0;
  } else if (a <= kTiny) {
    s = 0.0;
    t = clamp01(d2.dot(r) / e);
  } else if (e <= kTiny) {
    t = 0.0;
    s = clamp01(-d1.dot(r) / a);
  } else {
    return closest2(r, d1, a, 1.0 / a, d2, e, 1.0 / e, s, t);
  }
  return (r + s * d1 - t * d2).squaredNorm();
}

// Separating-axis test of the segment m +- w against the open box |x - c|_k < h_k: the box's
// three axes and the three cross products w x e_k (e.g. Ericson, sect. 5.3.3). No division.
inline bool segment_in_open_box(const Vec3& m, const Vec3& w, const Vec3& half) {
  const Vec3 aw = w.cwiseAbs();
  if (!(m.cwiseAbs().array() < (half + aw).array()).all()) return false;
  // (m x w) . e_k against the box's extent along w x e_k; an extent of 0 means w is along e_k
  // and the axis is degenerate (it separates nothing).
  const Vec3 mw = m.cross(w).cwiseAbs();
  const Vec3 ext(half.y() * aw.z() + half.z() * aw.y(), half.x() * aw.z() + half.z() * aw.x(),
                 half.x() * aw.y() + half.y() * aw.x());
  return ((mw.array() < ext.array()) || (ext.array() == 0.0)).all();
}

}  // namespace

double segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1,
                        double* s_out, double* t_out) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0;
  double s = 0.0, t = 0.0;
  const double d2min = segment_distance2(p0, d1, d1.squaredNorm(), q0, d2, d2.squaredNorm(), s, t);
  if (s_out != nullptr) *s_out = s;
  if (t_out != nullptr) *t_out = t;
  return std::sqrt(d2min);
}

bool segment_crosses_box(const Vec3& p0, const Vec3& p1, const Vec3& centre, const Vec3& half,
                         double t_end) {
  const Vec3 w = 0.5 * t_end * (p1 - p0);
  return segment_in_open_box(p0 + w - centre, w, half);
}

InterferenceOptions default_interference_options(const RobotModel& robot, double cable_radius_m) {
  InterferenceOptions o;
  // No radius given: each cable's own, half the robot file's (per-cable or default) diameter.
  if (cable_radius_m > 0.0)
    o.cable_radius_m.setConstant(robot.num_cables(), cable_radius_m);
  else
    o.cable_radius_m = 0.5 * robot.cable_diameter_m();
  o.box_centre_m.setZero();
  o.box_half_m.setConstant(robot.params().platform_half_size_m);
  const Mat3M& a = robot.frame_anchors();
  const Mat3M& b = robot.platform_anchors();
  constexpr double kShared2 = 1e-18;  // anchors within 1e-9 m are one anchor
  for (int i = 0; i < robot.num_cables(); ++i)
    for (int j = 0; j < robot.num_cables(); ++j)
      if (j != i && ((a.col(i) - a.col(j)).squaredNorm() < kShared2 ||
                     (b.col(i) - b.col(j)).squaredNorm() < kShared2))
        o.shared_anchor[static_cast<std::size_t>(i)] |= static_cast<std::uint16_t>(1u << j);
  return o;
}

InterferenceOptions anchor_box_interference_options(const RobotModel& robot,
                                                    double cable_radius_m) {
  InterferenceOptions o = default_interference_options(robot, cable_radius_m);
  const Mat3M& b = robot.platform_anchors();
  const Vec3 lo = b.rowwise().minCoeff(), hi = b.rowwise().maxCoeff();
  o.box_centre_m = 0.5 * (lo + hi);
  o.box_half_m = 0.5 * (hi - lo);
  return o;
}

namespace {

// Supporting planes of the convex hull of pts (brute force over the triples, n <= 2 kMaxCables:
// at most 2024 triples, once per robot): the plane of a non-degenerate triple is a facet plane
// if every point is on one side of it within tol. Equal planes (coplanar triples) are kept once.
// Returns false if the points are coplanar (no triple has points off its plane).
bool hull_planes(const std::vector<Vec3>& pts, double tol, InterferenceOptions& o) {
  const int n = static_cast<int>(pts.size());
  bool solid = false;
  o.num_planes = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) {
        Vec3 nrm = (pts[j] - pts[i]).cross(pts[k] - pts[i]);
        const double len = nrm.norm();
        if (!(len > tol * tol)) continue;  // (nearly) collinear
        nrm /= len;
        double d = nrm.dot(pts[i]);
        double above = 0.0, below = 0.0;
        for (const Vec3& q : pts) {
          above = std::max(above, nrm.dot(q) - d);
          below = std::max(below, d - nrm.dot(q));
        }
        if (above > tol && below > tol) continue;    // points on both sides: not a facet
        if (above <= tol && below <= tol) continue;  // every point on this plane
        solid = true;
        if (above > tol) {  // make the normal point away from the points
          nrm = -nrm;
          d = -d;
        }
        bool seen = false;
        for (int q = 0; q < o.num_planes && !seen; ++q)
          seen = (o.plane_normal[static_cast<std::size_t>(q)] - nrm).norm() < 1e-9 &&
                 std::abs(o.plane_offset_m[static_cast<std::size_t>(q)] - d) < tol;
        if (!seen && o.num_planes < kMaxHullPlanes) {
          o.plane_normal[static_cast<std::size_t>(o.num_planes)] = nrm;
          o.plane_offset_m[static_cast<std::size_t>(o.num_planes)] = d;
          ++o.num_planes;
        }
      }
  return solid;
}

}  // namespace

InterferenceOptions hull_interference_options(const RobotModel& robot, double cable_radius_m) {
  InterferenceOptions o = default_interference_options(robot, cable_radius_m);
  const Mat3M& b = robot.platform_anchors();
  std::vector<Vec3> pts;
  double spread = 0.0;
  for (int i = 0; i < robot.num_cables(); ++i) {
    bool dup = false;
    for (const Vec3& q : pts) dup = dup || (q - b.col(i)).squaredNorm() < 1e-18;
    if (!dup) pts.emplace_back(b.col(i));
    for (const Vec3& q : pts) spread = std::max(spread, (q - b.col(i)).norm());
  }
  const double tol = 1e-9 * std::max(1.0, spread);
  if (!hull_planes(pts, tol, o)) {
    // A flat plate: the anchors' polygon moved both ways along its normal.
    Vec3 nrm = Vec3::Zero();
    for (std::size_t i = 0; i < pts.size() && nrm.isZero(); ++i)
      for (std::size_t j = i + 1; j < pts.size() && nrm.isZero(); ++j)
        for (std::size_t k = j + 1; k < pts.size() && nrm.isZero(); ++k) {
          const Vec3 c = (pts[j] - pts[i]).cross(pts[k] - pts[i]);
          if (c.norm() > tol * tol) nrm = c.normalized();
        }
    if (nrm.isZero()) {  // collinear or one anchor: no solid to cross, keep the default box
      o.num_planes = 0;
      return o;
    }
    const std::size_t n = pts.size();
    for (std::size_t i = 0; i < n; ++i) {
      pts.push_back(pts[i] - 0.025 * spread * nrm);
      pts[i] += 0.025 * spread * nrm;
    }
    hull_planes(pts, tol, o);
  }
  return o;
}

bool segment_crosses_polytope(const Vec3& p0, const Vec3& p1, const InterferenceOptions& options,
                              double shrink) {
  // Cyrus-Beck: the part of p0 + t (p1 - p0), t in [0, 1], strictly inside every half-space.
  const Vec3 w = p1 - p0;
  double t_lo = 0.0, t_hi = 1.0;
  for (int k = 0; k < options.num_planes; ++k) {
    const Vec3& nk = options.plane_normal[static_cast<std::size_t>(k)];
    const double num = options.plane_offset_m[static_cast<std::size_t>(k)] - shrink - nk.dot(p0);
    const double den = nk.dot(w);  // den t < num
    if (den > 0.0)
      t_hi = std::min(t_hi, num / den);
    else if (den < 0.0)
      t_lo = std::max(t_lo, num / den);
    else if (!(num > 0.0))
      return false;
    if (!(t_lo < t_hi)) return false;
  }
  return true;
}

InterferenceResult check_interference(const RobotModel& robot, const Pose& pose,
                                      const KinematicsData& kd,
                                      const InterferenceOptions& options) {
  const int m = robot.num_cables();
  const Mat3M& b = robot.platform_anchors();
  InterferenceResult res;
  double best2 = std::numeric_limits<double>::infinity();
  double len2[kMaxCables], inv_len2[kMaxCables];
  for (int i = 0; i < m; ++i) {
    len2[i] = kd.l.col(i).squaredNorm();
    inv_len2[i] = 1.0 / len2[i];
  }
  for (int i = 0; i < m; ++i) {
    const Vec3 pi = kd.exit.col(i), di = kd.l.col(i);
    const unsigned skip = options.shared_anchor[static_cast<std::size_t>(i)];
    for (int j = i + 1; j < m; ++j) {
      if (skip & (1u << j)) continue;
      double s, t;
      const double d2 =
          len2[i] > 0.0 && len2[j] > 0.0
              ? closest2(Vec3(pi - kd.exit.col(j)), di, len2[i], inv_len2[i], kd.l.col(j), len2[j],
                         inv_len2[j], s, t)
              : segment_distance2(pi, di, len2[i], kd.exit.col(j), kd.l.col(j), len2[j], s, t);
      if (d2 < best2) {
        best2 = d2;
        res.closest_i = i;
        res.closest_j = j;
      }
      const double contact = options.cable_radius_m[i] + options.cable_radius_m[j];
      if (d2 < contact * contact) {
        ++res.cable_cable;
        res.cables |= (1u << i) | (1u << j);
      }
    }
  }
  res.min_distance_m = std::sqrt(best2);

  // Cable-platform, in the platform frame: the cable runs from R^T (C - p) to b_i. The box is
  // shrunk by end_tolerance_m, so an anchor on its surface stays outside it.
  const Mat3& R = pose.R_world_platform;
  const Vec3 half = (options.box_half_m.array() - options.end_tolerance_m).max(0.0).matrix();
  for (int i = 0; i < m; ++i) {
    const Vec3 c = R.transpose() * (kd.exit.col(i) - pose.p_world);
    const Vec3 w = 0.5 * (b.col(i) - c);
    if (options.num_planes > 0
            ? segment_crosses_polytope(c, b.col(i), options, options.end_tolerance_m)
            : segment_in_open_box(c + w - options.box_centre_m, w, half)) {
      ++res.cable_platform;
      res.cables |= 1u << i;
    }
  }
  return res;
}

}  // namespace cdpr
