// Workspace analysis: wrench closure and wrench feasibility of poses, grid scans over positions
// (fixed orientation) and orientations (fixed position), and seeded random feasible poses.
//
// Wrench-feasible pose: every wrench of the set {nominal + d : |d_k| <= half_range_k} can be
// produced with each tension in its cable's [t_min, t_max]. The tensions that produce a wrench form
// a convex set and the box is the convex hull of its 2^6 = 64 vertices, so checking the vertices
// suffices. The margin is the minimum slack (see tension_slack): the largest s such that every
// wrench of the set is produced within [t_min + s, t_max - s] (N); feasible <=> margin >= 0.
// The slack is concave in the wrench, so its minimum over the box is at a vertex too. A pose with a
// cable outside its [length_min, length_max] is not feasible either. More metrics per pose:
// cdpr/workspace/workspace_metrics.hpp (docs/MODEL.md §Workspace metrics).
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <vector>

#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/types.hpp"
#include "cdpr/workspace/interference.hpp"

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
  bool full_rank = false;         ///< rank W = 6
  bool wrench_closure = false;    ///< a strictly positive t with W t = 0 exists
  bool feasible = false;          ///< the whole wrench set within [t_min, t_max], lengths in range
  double margin_N = 0.0;          ///< min slack over the set; -inf when rank-deficient
  int cables_outside_length = 0;  ///< cables outside their [length_min, length_max]
};

/// The number of cables with a length outside their robot's [length_min, length_max].
int cables_outside_length_limits(const RobotModel& robot, const VecM& L);

/// The metrics of workspace_metrics.hpp at one pose.
struct PoseMetrics {
  InterferenceResult interference;
  double capacity_margin_N = 0.0;  ///< -inf when rank-deficient
  double tension_factor = 0.0;     ///< 0 without wrench closure
  double cond_W = 0.0;             ///< of the scaled W; inf when rank-deficient
};

struct MetricOptions {
  double characteristic_length_m = 0.0;  ///< <= 0: the robot's platform half size
};

/// What a scan computes beyond PoseCapability.
struct ScanOptions {
  bool metrics = false;  ///< fill ScanRow::metrics
  MetricOptions metric;
};

/// Total-orientation workspace: the rotations R0 exp(theta u) with u each vertex of the
/// icosphere of `axis_level` subdivisions and theta = k half_angle / angle_steps, k = 1..steps,
/// plus R0 itself (docs/MODEL.md §Workspace metrics).
struct ConeSampling {
  double half_angle_rad = 0.0;
  int axis_level = 1;   ///< 12, 42, 162, ... axes
  int angle_steps = 2;  ///< angles per axis
};
/// The rotations of the cone about R0 (1 + axes x steps).
std::vector<Mat3> cone_rotations(const Mat3& R0, const ConeSampling& cone);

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
  PoseMetrics metrics;  ///< only with ScanOptions::metrics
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
                          const Vec6& disturbance_half_range, const ScanOptions& options = {});

/// The same grid; a position is feasible if every rotation of the cone about R_world_platform is
/// (total-orientation workspace), judged by the capacity margin's sign (feasible_by_capacity,
/// workspace_metrics.hpp): capability.feasible is the conjunction over the cone, margin_N the
/// smallest capacity margin (N, moments at the platform's half size), full_rank and
/// wrench_closure those of the cone's centre, whose rotation vector the rows carry.
ScanResult scan_total_orientation(const RobotModel& robot, const Vec3& lo_m, const Vec3& hi_m,
                                  const std::array<int, 3>& counts, const Mat3& R_world_platform,
                                  const ConeSampling& cone, const Vec6& disturbance_half_range);

/// Grid of rotation vectors phi in [-max_angle, max_angle]^3 (n per axis), R = exp(phi), at
/// fixed position p. Parallel (OpenMP), deterministic.
ScanResult scan_orientations(const RobotModel& robot, const Vec3& p_world_m, double max_angle_rad,
                             int n_per_axis, const Vec6& disturbance_half_range,
                             const ScanOptions& options = {});

/// CSV: x_m,y_m,z_m,rx_rad,ry_rad,rz_rad,full_rank,wrench_closure,feasible,margin_N; with
/// `metrics` also lengths_ok,interference,cable_cable,cable_platform,capacity_margin_N,
/// tension_factor,cond_W.
void write_scan_csv(std::ostream& os, const ScanResult& scan, bool metrics = false);

/// n seeded random wrench-feasible poses: position uniform in [lo, hi], rotation about a
/// uniform random axis by an angle uniform in [0, max_angle]. Throws std::runtime_error if
/// fewer than n are found in 1000 n draws.
std::vector<Pose> random_feasible_poses(const RobotModel& robot, int n, std::uint64_t seed,
                                        const Vec3& lo_m, const Vec3& hi_m, double max_angle_rad,
                                        const Vec6& disturbance_half_range);

}  // namespace cdpr
