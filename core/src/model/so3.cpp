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
  // acos(trace) form loses digits. The quaternion is not normalised: with q = k (cos(a/2),
  // sin(a/2) u), k > 0, both a = 2 atan2(|v|, w) and a v / |v| are independent of k.
  Quat q(R);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the short way round, angle in [0, pi]
  const Vec3 v = q.vec();
  const double w = q.w();
  const double sn = v.norm();
  // Small angles (tracking errors are ~1e-6 rad): a / |v| = (2 / w) atan(x) / x, x = |v| / w,
  // by its series 1 - x^2/3 + x^4/5 - x^6/7 + x^8/9; the first term left out, x^10/11, is
  // below 1e-21 for x < 1e-2, far under double rounding. No atan2 call on the common path.
  if (sn < 1e-2 * w) {
    const double x2 = (sn / w) * (sn / w);
    const double series = 1.0 - x2 * (1.0 / 3 - x2 * (1.0 / 5 - x2 * (1.0 / 7 - x2 * (1.0 / 9))));
    return (2.0 * series / w) * v;
  }
  const double angle = 2.0 * std::atan2(sn, w);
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
