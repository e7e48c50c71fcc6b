// Pulley-aware cable geometry (docs/MODEL.md §Pulleys), written once for any scalar type like
// cable_length.hpp (double for inverse kinematics, ceres::Jet for forward kinematics).
//
// The cable arrives at the frame anchor a along the swivel axis z, wraps on a pulley of radius
// r that turns about z so that its plane contains the platform anchor B, and leaves it at the
// exit point C toward B. In the pulley plane, with x_P the unit horizontal direction from a
// toward B, rho = x_P . (B - a) and h = z . (B - a), the centre is M = (r, 0), B = (rho, h) and
//   d   = |B - M|,  f = sqrt(d^2 - r^2)                (free length, tangent from B)
//   MC  = the unit vector e = (B - M) / d turned by beta3 = atan2(f, r) toward z
//   C   = a + r x_P + r MC,  beta = pi - atan2(MC_z, MC_x)  (wrap angle, in [0, 2 pi))
//   L   = r beta + f,  u = (B - C) / f.
// Ldot = u . Bdot: the length of a cable wrapped on a fixed circle has gradient u in the plane
// (the arc gained equals the tangent point's travel), and moving B across the plane only turns
// the pulley about z, which changes rho and h to second order. With Bdot = v + w x E (E = R b),
// the Jacobian row is [u^T, (E x u)^T], paper eq. 5 with s replaced by u.
// With r = 0 every term reduces, bit for bit, to l = p + E - a, L = |l|, s = l / L.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "cdpr/kinematics/cable_length.hpp"
#include "cdpr/kinematics/kinematics.hpp"

namespace cdpr {

template <class T>
struct PulleyGeometry {
  Vec3T<T> exit;  ///< C, where the cable leaves the pulley (world)
  Vec3T<T> free;  ///< B - C
  Vec3T<T> u;     ///< (B - C) / |B - C|, the free segment's unit vector toward the platform
  T free_length;  ///< |B - C| (m)
  T wrap_angle;   ///< beta, the arc on the pulley (rad)
  T length;       ///< r beta + |B - C| (m)
};

/// The wrapped cable from frame anchor `a` (swivel axis `axis`, unit length, pulley radius
/// `r` >= 0) to the platform anchor B (world). If B is on the swivel axis the pulley's plane is
/// undefined and any plane gives the same length; axis.unitOrthogonal() is taken. If B is
/// inside the pulley circle (d < r) the free length is clamped to 0.
template <class T>
inline PulleyGeometry<T> pulley_geometry(const Vec3T<T>& B, const Eigen::Vector3d& a,
                                         const Eigen::Vector3d& axis, double r) {
  using std::atan2;  // ceres::atan2 / sqrt for Jets, by argument-dependent lookup
  using std::sqrt;
  const Vec3T<T> z = axis.cast<T>();
  const Vec3T<T> dB = B - a.cast<T>();
  const T h = z.dot(dB);
  const Vec3T<T> horiz = dB - h * z;
  const T rho2 = horiz.squaredNorm();
  Vec3T<T> xp;
  T rho;
  if (rho2 > T(0)) {
    rho = sqrt(rho2);
    xp = horiz * (T(1) / rho);
  } else {
    rho = T(0);
    xp = axis.unitOrthogonal().cast<T>();
  }
  const T mx = rho - T(r), mz = h;
  const T d2 = mx * mx + mz * mz;
  T f2 = d2 - T(r * r);
  if (f2 < T(0)) f2 = T(0);
  const T inv_d = T(1) / sqrt(d2);
  const T cb = T(r) * inv_d, sb = sqrt(f2) * inv_d;  // cos, sin of beta3
  const T ex = mx * inv_d, ez = mz * inv_d;
  const T cx = ex * cb - ez * sb, cz = ex * sb + ez * cb;  // MC, e turned by beta3
  PulleyGeometry<T> g;
  g.exit = a.cast<T>() + (T(r) * (T(1) + cx)) * xp + (T(r) * cz) * z;
  g.free = B - g.exit;
  g.free_length = sqrt(g.free.squaredNorm());
  g.u = g.free * (T(1) / g.free_length);
  g.wrap_angle = T(M_PI) - atan2(cz, cx);
  g.length = T(r) * g.wrap_angle + g.free_length;
  return g;
}

/// inverse_kinematics for a robot with pulleys: pulley_geometry's equations for the cables with
/// a pulley of radius > 0 (rearranged for speed, equal to it to rounding), the straight cable
/// for the others. inverse_kinematics calls it when robot.has_pulleys().
void inverse_kinematics_with_pulleys(const RobotModel& robot, const Pose& pose, KinematicsData& d);

namespace detail {
/// The inverse kinematics' atan2 for the wrap angle, within 4.5e-16 of std::atan2 (a few ulp)
/// and about twice as fast; (0, 0) as std::atan2. No special handling of infinities or NaN.
double atan2_fast(double y, double x);
}  // namespace detail

}  // namespace cdpr
