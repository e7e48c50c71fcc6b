// Workspace analysis: wrench closure and wrench feasibility of poses, grid scans over positions
// (fixed orientation) and orientations (fixed position), and seeded random feasible poses.
//
// Wrench-feasible pose: every wrench of the set {nominal + d : |d_k| <= half_range_k} can be
// produced with each tension in its cable's [t_min, t_max]. The tensions that produce a wrench form
// a convex set and the box is the convex hull of its 2^6 = 64 vertices, so checking the vertices
// suffices. The margin is the minimum slack (see tension_slack): the largest s such that every
// wrench of the set is produced within [t_min + s, t_max - s] (N); feasible <=> margin >= 0.
// The slack is concave in the wrench, so its minimum over the box is at a vertex too.
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <vector>

#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/types.hpp"

namespace cdpr {

/// The wrenches a pose must sustain: nominal + d, |d_k| <= half_range_k (N, N m).
struct WrenchSet {
  Vec6 nominal = Vec6::Zero();
  Vec6 half_range = Vec6::Zero();
};

/// Gravity-holding wrench of `robot` at orientation R plus a disturbance box.
WrenchSet gravity_wrench_set(const RobotModel& robot, const Mat3& R_world_platform,
                             const Vec6& disturbance_half_range);

struct PoseCapability {
  bool full_rank = false;       ///< rank W = 6
  bool wrench_closure = false;  ///< a strictly positive t with W t = 0 exists
  bool feasible = false;        ///< the whole wrench set within [t_min, t_max]
  double margin_N = 0.0;        ///< min slack over the set; -inf when rank-deficient
};

/// Wrench closure of a 6 x m structure matrix (m = 7..10).
bool wrench_closure(const Mat6M& W);
/// Minimum slack over the 64 vertices of the wrench set (N); -inf when rank-deficient.
double wrench_set_margin(const Mat6M& W, const WrenchSet& set, const TensionBounds& bounds);

/// Evaluates one pose with the wrench set gravity + disturbance box (uses kd as scratch).
PoseCapability evaluate_pose(const RobotModel& robot, const Pose& pose,
                             const Vec6& disturbance_half_range, KinematicsData& kd);

struct ScanRow {
  Pose pose;
  Vec3 rotation_vector_rad = Vec3::Zero();  ///< log of R_world_platform
  PoseCapability capability;
};

struct ScanResult {
  std::vector<ScanRow> rows;
  double feasible_fraction = 0.0;
  double feasible_volume_m3 = 0.0;  ///< position scans: fraction x box volume; else 0
};

/// Grid of counts[k] >= 1 points per axis over [lo, hi] (a single point sits at the middle),
/// at fixed orientation R. Rows in x-fastest order. Parallel (OpenMP), deterministic.
ScanResult scan_positions(const RobotModel& robot, const Vec3& lo_m, const Vec3& hi_m,
                          const std::array<int, 3>& counts, const Mat3& R_world_platform,
                          const Vec6& disturbance_half_range);

/// Grid of rotation vectors phi in [-max_angle, max_angle]^3 (n per axis), R = exp(phi), at
/// fixed position p. Parallel (OpenMP), deterministic.
ScanResult scan_orientations(const RobotModel& robot, const Vec3& p_world_m, double max_angle_rad,
                             int n_per_axis, const Vec6& disturbance_half_range);

/// CSV: x_m,y_m,z_m,rx_rad,ry_rad,rz_rad,full_rank,wrench_closure,feasible,margin_N
void write_scan_csv(std::ostream& os, const ScanResult& scan);

/// n seeded random wrench-feasible poses: position uniform in [lo, hi], rotation about a
/// uniform random axis by an angle uniform in [0, max_angle]. Throws std::runtime_error if
/// fewer than n are found in 1000 n draws.
std::vector<Pose> random_feasible_poses(const RobotModel& robot, int n, std::uint64_t seed,
                                        const Vec3& lo_m, const Vec3& hi_m, double max_angle_rad,
                                        const Vec6& disturbance_half_range);

}  // namespace cdpr
