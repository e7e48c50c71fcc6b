// Newton-Euler terms of the rigid platform, written once for any scalar type.
//
// About the reference point G (the platform origin) with the centre of mass at c = R c_B and
// the inertia I_c = R I_B R^T about the centre of mass, both in the world frame:
//   f   = m (a + w_dot x c + w x (w x c) - g),
//   n_G = I_c w_dot + w x I_c w + c x f,
// i.e. [f; n_G] = M xddot + H + G with xddot = [a; w_dot] and
//   M = [m I, -m [c]x; m [c]x, I_c - m [c]x [c]x],
//   H = [m w x (w x c); w x I_c w + m c x (w x (w x c))],
//   G = -[m g; m c x g].
// The scalar is a template parameter (double for the plant and the controllers' model,
// ceres::Jet for the automatic derivatives of dynamic identification), as Pinocchio does.
#pragma once

#include <Eigen/Core>

namespace cdpr {

/// The platform's inertial parameters expressed in the world frame at one orientation R.
template <class T>
struct RigidBodyInWorld {
  T mass;                    ///< m (kg)
  Eigen::Matrix<T, 3, 1> c;  ///< R c_B, centre of mass from G (m)
  Eigen::Matrix<T, 3, 3> I;  ///< R I_B R^T, inertia about the centre of mass (kg m^2)
};

template <class T>
EIGEN_ALWAYS_INLINE RigidBodyInWorld<T> rigid_body_in_world(
    const T& mass, const Eigen::Matrix<T, 3, 1>& com_B, const Eigen::Matrix<T, 3, 3>& inertia_B,
    const Eigen::Matrix<T, 3, 3>& R_world_platform) {
  RigidBodyInWorld<T> b;
  b.mass = mass;
  b.c = R_world_platform * com_B;
  b.I = R_world_platform * inertia_B * R_world_platform.transpose();
  return b;
}

/// [v]x with [v]x u = v x u.
template <class T>
inline Eigen::Matrix<T, 3, 3> skew_matrix(const Eigen::Matrix<T, 3, 1>& v) {
  Eigen::Matrix<T, 3, 3> S;
  S << T(0), -v.z(), v.y(), v.z(), T(0), -v.x(), -v.y(), v.x(), T(0);
  return S;
}

/// Spatial mass matrix M about G (6 x 6, world frame).
template <class T>
inline Eigen::Matrix<T, 6, 6> rigid_body_mass_matrix(const RigidBodyInWorld<T>& b) {
  // -[c]x [c]x = |c|^2 I - c c^T: no 3 x 3 product.
  const T m = b.mass;
  const Eigen::Matrix<T, 3, 1> mc = m * b.c;
  Eigen::Matrix<T, 6, 6> M;
  M.template topLeftCorner<3, 3>() = m * Eigen::Matrix<T, 3, 3>::Identity();
  M.template topRightCorner<3, 3>() = -skew_matrix(mc);
  M.template bottomLeftCorner<3, 3>() = skew_matrix(mc);
  M.template bottomRightCorner<3, 3>() = b.I - mc * b.c.transpose();
  M.template bottomRightCorner<3, 3>().diagonal().array() += mc.dot(b.c);
  return M;
}

/// Centrifugal and gyroscopic terms H at the angular velocity w (world frame).
template <class T>
inline Eigen::Matrix<T, 6, 1> rigid_body_bias(const RigidBodyInWorld<T>& b,
                                              const Eigen::Matrix<T, 3, 1>& w) {
  const Eigen::Matrix<T, 3, 1> centripetal = w.cross(w.cross(b.c));  // acceleration of c
  Eigen::Matrix<T, 6, 1> H;
  H.template head<3>() = b.mass * centripetal;
  H.template tail<3>() = w.cross(b.I * w) + b.mass * b.c.cross(centripetal);
  return H;
}

/// Gravity-holding wrench G for the gravity vector g (world frame).
template <class T>
inline Eigen::Matrix<T, 6, 1> rigid_body_gravity(const RigidBodyInWorld<T>& b,
                                                 const Eigen::Matrix<T, 3, 1>& g) {
  Eigen::Matrix<T, 6, 1> G;
  G.template head<3>() = -b.mass * g;
  G.template tail<3>() = -b.mass * b.c.cross(g);
  return G;
}

/// The wrench about G the platform needs for the acceleration xddot = [a; w_dot] at the angular
/// velocity w under gravity g, M xddot + H + G, evaluated as the Newton-Euler equations above
/// without forming M: a residual needs the wrench only, and with Jets this costs a fraction of
/// the 6 x 6 product (tests/test_scalar_templates.cpp checks both forms against each other).
template <class T>
EIGEN_ALWAYS_INLINE Eigen::Matrix<T, 6, 1> rigid_body_wrench(const RigidBodyInWorld<T>& b,
                                                             const Eigen::Matrix<T, 3, 1>& w,
                                                             const Eigen::Matrix<T, 6, 1>& xddot,
                                                             const Eigen::Matrix<T, 3, 1>& g) {
  const auto a = xddot.template head<3>();  // views, not copies (a Jet is large)
  const auto alpha = xddot.template tail<3>();
  Eigen::Matrix<T, 6, 1> out;
  out.template head<3>() = b.mass * (a + alpha.cross(b.c) + w.cross(w.cross(b.c)) - g);
  out.template tail<3>() = b.I * alpha + w.cross(b.I * w) + b.c.cross(out.template head<3>());
  return out;
}

}  // namespace cdpr
