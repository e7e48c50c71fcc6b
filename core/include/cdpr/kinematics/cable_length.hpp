// The cable length model (paper eqs. 1-2), written once for any scalar type.
//
// l_i = p + R b_i - a_i and L_i = |l_i|, with p the platform origin G and R = ^A R_B. The scalar
// is a template parameter (double for inverse kinematics, ceres::Jet for the automatic
// derivatives of forward kinematics and calibration), as Pinocchio templates its algorithms. The
// rotation is any Eigen rotation with `R * v`: a 3 x 3 matrix, an Eigen::Quaternion (Eigen
// order x, y, z, w, as ceres::EigenQuaternionManifold) or an Eigen::Map of either.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace cdpr {

template <class T>
using Vec3T = Eigen::Matrix<T, 3, 1>;

/// One cable at one pose: E = R b (the platform anchor from G, world frame), l = p + E - a
/// (paper eq. 1, from A_i to B_i) and L = |l| (paper eq. 2).
template <class T>
struct CableGeometry {
  Vec3T<T> E;
  Vec3T<T> l;
  T L;
};

template <class T, class Rotation>
inline CableGeometry<T> cable_geometry(const Vec3T<T>& p, const Rotation& R, const Vec3T<T>& a,
                                       const Vec3T<T>& b) {
  using std::sqrt;  // ceres::sqrt for Jets, by argument-dependent lookup
  CableGeometry<T> c;
  c.E = R * b;
  c.l = p + c.E - a;
  c.L = sqrt(c.l.squaredNorm());
  return c;
}

/// L = |p + R b - a| (paper eqs. 1-2).
template <class T, class Rotation>
inline T cable_length(const Vec3T<T>& p, const Rotation& R, const Vec3T<T>& a, const Vec3T<T>& b) {
  return cable_geometry(p, R, a, b).L;
}

}  // namespace cdpr
