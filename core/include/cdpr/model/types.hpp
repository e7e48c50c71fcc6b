// Fixed-capacity Eigen types for the hot path.
//
// The number of cables m is a run-time property of the robot (7 <= m <= kMaxCables), but every
// matrix that depends on m has a compile-time maximum size, so none of them touches the heap.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cdpr {

inline constexpr int kMaxCables = 12;
inline constexpr double kGravity_m_s2 = 9.81;

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Quat = Eigen::Quaterniond;

/// m-vector (cable lengths, tensions), at most kMaxCables entries, never heap-allocated.
using VecM = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxCables, 1>;
/// 3 x m (anchor positions, unit vectors).
using Mat3M = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxCables>;
/// m x 6 (the Jacobian J of paper eq. 5).
using MatM6 = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::ColMajor, kMaxCables, 6>;
/// 6 x m (the structure matrix W = -J^T).
using Mat6M = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxCables>;
/// m x m.
using MatMM =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxCables, kMaxCables>;

/// Per-cable tension bounds (N): lo[i] <= t_i <= hi[i], one entry per cable. Fixed capacity
/// (never on the heap), so a controller passes its robot's bounds into the tension distribution
/// inside the control step.
struct TensionBounds {
  VecM lo, hi;
  TensionBounds() = default;
  TensionBounds(const VecM& lo_N, const VecM& hi_N) : lo(lo_N), hi(hi_N) {}
  /// The same bounds [lo_N, hi_N] on each of m cables.
  static TensionBounds uniform(int m, double lo_N, double hi_N) {
    return TensionBounds(VecM::Constant(m, lo_N), VecM::Constant(m, hi_N));
  }
  int size() const { return static_cast<int>(lo.size()); }
  /// The bounds narrowed by s on both sides: [lo + s, hi - s] (s < 0 widens them).
  TensionBounds shrunk(double s) const { return TensionBounds(lo.array() + s, hi.array() - s); }
};

/// Platform pose: position of G in the world frame A and rotation ^A R_B.
struct Pose {
  Vec3 p_world = Vec3::Zero();
  Mat3 R_world_platform = Mat3::Identity();
};

/// Skew-symmetric matrix [v]x with [v]x u = v x u.
inline Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

}  // namespace cdpr
