#include "cdpr/model/so3.hpp"

#include <cmath>

namespace cdpr {

Mat3 exp_so3(const Vec3& phi_rad) {
  const double th2 = phi_rad.squaredNorm();
  const Mat3 K = skew(phi_rad);
  double a, b;  // R = I + a K + b K^2
  if (th2 < 1e-12) {
    // Taylor series; the truncation error is below 1e-24 here.
    a = 1.0 - th2 / 6.0;
    b = 0.5 - th2 / 24.0;
  } else {
    const double th = std::sqrt(th2);
    a = std::sin(th) / th;
    b = (1.0 - std::cos(th)) / th2;
  }
  return Mat3::Identity() + a * K + b * K * K;
}

Vec3 log_so3(const Mat3& R) {
  // Through the quaternion: atan2-based, so it stays accurate near 0 and near pi, where the
  // acos(trace) form loses digits.
  Quat q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the short way round, angle in [0, pi]
  const Vec3 v = q.vec();
  const double sn = v.norm();
  if (sn < 1e-12) return 2.0 * v / q.w();  // 2 atan2(sn, w) / sn -> 2 / w
  const double angle = 2.0 * std::atan2(sn, q.w());
  return (angle / sn) * v;
}

Vec6 pose_error(const Pose& desired, const Pose& actual) {
  Vec6 e;
  e.head<3>() = desired.p_world - actual.p_world;
  e.tail<3>() = log_so3(desired.R_world_platform * actual.R_world_platform.transpose());
  return e;
}

double orthonormality_error(const Mat3& R) {
  return (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
}

}  // namespace cdpr
