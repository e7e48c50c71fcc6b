#include "cdpr/kinematics/pulley.hpp"

#include <cmath>

namespace cdpr {

namespace detail {

// Octant reduction to lo / hi in [0, 1], then to |t| <= tan(pi / 8) with
// atan(x) = pi / 4 + atan((x - 1) / (x + 1)) (one division either way), and on that interval
// atan(t) = t + t z p(z), z = t^2, with p the degree-10 Chebyshev interpolant of
// (atan(t) / t - 1) / z on z in [0, tan^2(pi / 8)] (coefficients near the Taylor series'
// -1/3, 1/5, -1/7, ...; interpolation error below 1e-16 in atan). tests/test_pulley.cpp checks it
// against std::atan2 in every octant.
double atan2_fast(double y, double x) {
  constexpr double kTanPi8 = 0.41421356237309504880;  // sqrt(2) - 1
  constexpr double kPi4 = 0.78539816339744830962, kPi2 = 1.57079632679489661923,
                   kPi = 3.14159265358979323846;
  const double ax = std::abs(x), ay = std::abs(y);
  const bool swap = ay > ax;
  const double lo = swap ? ax : ay, hi = swap ? ay : ax;
  const bool shift = lo > kTanPi8 * hi;
  const double t = hi > 0.0 ? (shift ? (lo - hi) / (lo + hi) : lo / hi) : 0.0;
  const double z = t * t;
  double p = -0.017565045668478961;
  p = p * z + 0.038015053942838953;
  p = p * z - 0.050472251350639034;
  p = p * z + 0.058516881033537728;
  p = p * z - 0.066638802872207498;
  p = p * z + 0.076921481036050177;
  p = p * z - 0.090909036284955502;
  p = p * z + 0.11111111013520655;
  p = p * z - 0.14285714285149778;
  p = p * z + 0.20000000000002555;
  p = p * z - 0.33333333333333326;
  double a = (shift ? kPi4 : 0.0) + (t + t * z * p);
  if (swap) a = kPi2 - a;
  if (x < 0.0) a = kPi - a;
  return y < 0.0 ? -a : a;
}

}  // namespace detail

namespace {

// pulley_geometry<double> rearranged for speed, the same equations (pulley.hpp): with
// m = (rho - r, h), d2 = |m|^2 and f = sqrt(d2 - r^2), MC = (r m_x - f m_z, f m_x + r m_z) / d2,
// so the wrap angle needs no normalisation (atan2 is scale-free), and 1 / rho, 1 / d2 and 1 / f
// come from one division. The free segment's length is f (|B - C| to rounding).
struct PulleyOut {
  Vec3 exit, free, u;
  double length;
};

inline PulleyOut fast_pulley(const Vec3& B, const Vec3& a, const Vec3& z, double r) {
  const Vec3 dB = B - a;
  const double h = z.dot(dB);
  const Vec3 horiz = dB - h * z;
  const double rho2 = horiz.squaredNorm();
  if (!(rho2 > 0.0)) {  // B on the swivel axis: the reference implementation's choice
    const PulleyGeometry<double> g = pulley_geometry<double>(B, a, z, r);
    return {g.exit, g.free, g.u, g.length};
  }
  const double rho = std::sqrt(rho2);
  const double mx = rho - r, mz = h;
  const double d2 = mx * mx + mz * mz;
  const double f = std::sqrt(std::max(d2 - r * r, 0.0));
  const double q = 1.0 / (rho * d2 * f);
  const double inv_rho = q * d2 * f, inv_d2 = q * rho * f, inv_f = q * rho * d2;
  const double cx_n = r * mx - f * mz, cz_n = f * mx + r * mz;  // d2 MC
  PulleyOut o;
  o.exit = a + (r * (1.0 + cx_n * inv_d2) * inv_rho) * horiz + (r * cz_n * inv_d2) * z;
  o.free = B - o.exit;
  o.u = o.free * inv_f;
  o.length = r * (M_PI - detail::atan2_fast(cz_n, cx_n)) + f;
  return o;
}

}  // namespace

void inverse_kinematics_with_pulleys(const RobotModel& robot, const Pose& pose, KinematicsData& d) {
  const int m = robot.num_cables();
  const Mat3M& a = robot.frame_anchors();
  const Mat3M& b = robot.platform_anchors();
  const Mat3M& axes = robot.pulley_axes();
  const VecM& radii = robot.pulley_radii();
  for (int i = 0; i < m; ++i) {
    const Vec3 E = pose.R_world_platform * b.col(i);
    d.E.col(i) = E;
    // Radius 0 is the eyelet of the plain model, computed as inverse_kinematics does.
    if (robot.has_pulley(i) && radii[i] > 0.0) {
      const PulleyOut g = fast_pulley(Vec3(pose.p_world + E), a.col(i), axes.col(i), radii[i]);
      d.l.col(i) = g.free;
      d.L[i] = g.length;
      d.s.col(i) = g.u;
      d.exit.col(i) = g.exit;
      d.J.row(i).head<3>() = g.u.transpose();  // docs/MODEL.md §Pulleys: u replaces s
      d.J.row(i).tail<3>() = E.cross(g.u).transpose();
    } else {
      const Vec3 l = pose.p_world + E - a.col(i);
      const double L = std::sqrt(l.squaredNorm());
      const Vec3 s = l * (1.0 / L);
      d.l.col(i) = l;
      d.L[i] = L;
      d.s.col(i) = s;
      d.exit.col(i) = a.col(i);
      d.J.row(i).head<3>() = s.transpose();
      d.J.row(i).tail<3>() = E.cross(s).transpose();
    }
  }
}

}  // namespace cdpr
