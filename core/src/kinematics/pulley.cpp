#include "cdpr/kinematics/pulley.hpp"

#include <algorithm>
#include <cmath>

namespace cdpr {

namespace {

// Octant reduction to lo / hi in [0, 1], then to |t| <= tan(pi / 8) with
// atan(x) = pi / 4 + atan((x - 1) / (x + 1)) (one division either way), and on that interval
// atan(t) = t + t z p(z), z = t^2, with p the degree-10 Chebyshev interpolant of
// (atan(t) / t - 1) / z on z in [0, tan^2(pi / 8)] (coefficients near the Taylor series'
// -1/3, 1/5, -1/7, ...; interpolation error below 1e-16 in atan). Inlined into the loop over
// the cables; the octant branches repeat from one pose to the next and predict well.
// tests/test_pulley.cpp checks it against std::atan2 in every octant.
constexpr double kTanPi8 = 0.41421356237309504880;  // sqrt(2) - 1
constexpr double kPi4 = 0.78539816339744830962, kPi2 = 1.57079632679489661923,
                 kPi = 3.14159265358979323846;

// atan2(y, x) from t = (lo - hi) / (lo + hi) or lo / hi (lo, hi = min, max of |x|, |y|; the
// first when lo > tan(pi / 8) hi).
inline double atan2_finish(double t, double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const bool shift = std::min(ax, ay) > kTanPi8 * std::max(ax, ay);
  // p(z) by Estrin's scheme (latency of four multiply-adds instead of eleven).
  const double z = t * t, z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
  constexpr double c0 = -0.33333333333333326, c1 = 0.20000000000002555, c2 = -0.14285714285149778,
                   c3 = 0.11111111013520655, c4 = -0.090909036284955502, c5 = 0.076921481036050177,
                   c6 = -0.066638802872207498, c7 = 0.058516881033537728,
                   c8 = -0.050472251350639034, c9 = 0.038015053942838953,
                   c10 = -0.017565045668478961;
  const double p = ((c0 + c1 * z) + z2 * (c2 + c3 * z)) +
                   z4 * ((c4 + c5 * z) + z2 * (c6 + c7 * z)) + z8 * ((c8 + c9 * z) + z2 * c10);
  double a = (shift ? kPi4 : 0.0) + (t + t * z * p);
  if (ay > ax) a = kPi2 - a;
  if (x < 0.0) a = kPi - a;
  return std::copysign(a, y);
}

inline double atan2_kernel(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double lo = std::min(ax, ay), hi = std::max(ax, ay);
  const bool shift = lo > kTanPi8 * hi;
  return atan2_finish(shift ? (lo - hi) / (lo + hi) : lo / hi, y, x);
}

}  // namespace

namespace detail {
double atan2_fast(double y, double x) {
  if (x == 0.0 && y == 0.0) return std::atan2(y, x);
  return atan2_kernel(y, x);
}
}  // namespace detail

// pulley_geometry<double> rearranged for speed, the same equations (pulley.hpp): with
// m = (rho - r, h), d2 = |m|^2 and f = sqrt(d2 - r^2), d2 MC = (r m_x - f m_z, f m_x + r m_z),
// so the wrap angle needs no normalisation (atan2 is scale-free), and 1 / rho, 1 / d2 and 1 / f
// come from one division. The free segment's length is f (|B - C| to rounding).
void inverse_kinematics_with_pulleys(const RobotModel& robot, const Pose& pose, KinematicsData& d) {
  const int m = robot.num_cables();
  const Mat3M& a = robot.frame_anchors();
  const Mat3M& b = robot.platform_anchors();
  const Mat3M& axes = robot.pulley_axes();
  const VecM& radii = robot.pulley_radii();
  const Mat3& R = pose.R_world_platform;
  const Vec3& p = pose.p_world;
  // Each stage is a loop over the cables, so that the long latency chains of consecutive cables
  // (two square roots, one division, a polynomial) overlap instead of running one after another.
  // The division serves 1 / rho, 1 / d2, 1 / f and the wrap angle's atan2 (whose argument
  // (num / den) is known before it): square roots and divisions share one slow unit.
  double hx[kMaxCables], hy[kMaxCables], hz[kMaxCables], h[kMaxCables], rho[kMaxCables];
  double f[kMaxCables], d2[kMaxCables], num[kMaxCables], den[kMaxCables], cx[kMaxCables],
      cz[kMaxCables], q[kMaxCables];
  for (int i = 0; i < m; ++i) {
    const Vec3 E = R * b.col(i);
    d.E.col(i) = E;
    const Vec3 dB = p + E - a.col(i);
    const Vec3 z = axes.col(i);
    h[i] = z.dot(dB);
    hx[i] = dB.x() - h[i] * z.x();
    hy[i] = dB.y() - h[i] * z.y();
    hz[i] = dB.z() - h[i] * z.z();
  }
  for (int i = 0; i < m; ++i) rho[i] = std::sqrt(hx[i] * hx[i] + hy[i] * hy[i] + hz[i] * hz[i]);
  for (int i = 0; i < m; ++i) {
    const double r = radii[i];
    const double mx = rho[i] - r, mz = h[i];
    d2[i] = mx * mx + mz * mz;
    f[i] = std::sqrt(std::max(d2[i] - r * r, 0.0));
    cx[i] = r * mx - f[i] * mz;  // d2 MC
    cz[i] = f[i] * mx + r * mz;
    // atan2(cz, cx): octant reduction as in atan2_kernel, t = num / den.
    const double ax = std::abs(cx[i]), ay = std::abs(cz[i]);
    const double lo = std::min(ax, ay), hi = std::max(ax, ay);
    const double shift = lo > kTanPi8 * hi ? 1.0 : 0.0;
    num[i] = lo - shift * hi;  // exact: a product with 0 or 1
    den[i] = hi + shift * lo;
  }
  for (int i = 0; i < m; ++i) q[i] = 1.0 / (rho[i] * d2[i] * f[i] * den[i]);
  double beta[kMaxCables];
  for (int i = 0; i < m; ++i)
    beta[i] = kPi - atan2_finish(num[i] * (q[i] * (rho[i] * d2[i] * f[i])), cz[i], cx[i]);
  for (int i = 0; i < m; ++i) {
    const Vec3 E = d.E.col(i);
    const double r = radii[i];
    if (!robot.has_pulley(i) || !(r > 0.0) || !(rho[i] > 0.0)) {
      Vec3 s;
      if (robot.has_pulley(i) && r > 0.0) {  // B on the swivel axis
        const PulleyGeometry<double> g =
            pulley_geometry<double>(Vec3(p + E), a.col(i), axes.col(i), r);
        d.exit.col(i) = g.exit;
        d.l.col(i) = g.free;
        d.L[i] = g.length;
        s = g.u;
      } else {  // radius 0 is the plain model's eyelet, computed as inverse_kinematics does
        const Vec3 l = p + E - a.col(i);
        const double L = std::sqrt(l.squaredNorm());
        s = l * (1.0 / L);
        d.exit.col(i) = a.col(i);
        d.l.col(i) = l;
        d.L[i] = L;
      }
      d.s.col(i) = s;
      d.J.row(i).head<3>() = s.transpose();
      d.J.row(i).tail<3>() = E.cross(s).transpose();
      continue;
    }
    const double inv_rho = q[i] * den[i] * d2[i] * f[i], inv_d2 = q[i] * den[i] * rho[i] * f[i];
    const double inv_f = q[i] * den[i] * rho[i] * d2[i];
    const double k1 = r * (1.0 + cx[i] * inv_d2) * inv_rho, k2 = r * cz[i] * inv_d2;
    const Vec3 C = a.col(i) + k1 * Vec3(hx[i], hy[i], hz[i]) + k2 * axes.col(i);
    const Vec3 l = p + E - C;
    const Vec3 u = l * inv_f;
    d.exit.col(i) = C;
    d.l.col(i) = l;
    d.L[i] = r * beta[i] + f[i];
    d.s.col(i) = u;
    d.J.row(i).head<3>() = u.transpose();  // docs/MODEL.md §Pulleys: u replaces s
    d.J.row(i).tail<3>() = E.cross(u).transpose();
  }
}

}  // namespace cdpr
