// Interference at one pose (docs/MODEL.md §Interference): cable-cable contact, as the distance
// between the straight free segments against the sum of the cable radii, and cables that cross
// the platform's box. Allocation-free; for the workspace tools and the simulator.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/types.hpp"

namespace cdpr {

/// Minimum distance between the segments [p0, p1] and [q0, q1]; robust for parallel and
/// degenerate (point) segments. If s, t are non-null they receive the parameters in [0, 1] of
/// a closest pair of points p0 + s (p1 - p0), q0 + t (q1 - q0).
double segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1,
                        double* s = nullptr, double* t = nullptr);

/// True if the segment [p0, p1] meets the box |x - c|_k < h_k (k = x, y, z, open: touching a face
/// is not a crossing) at a parameter in [0, t_end].
bool segment_crosses_box(const Vec3& p0, const Vec3& p1, const Vec3& centre, const Vec3& half,
                         double t_end = 1.0);

/// Facets of a convex hull of at most kMaxCables points (2 n - 4 triangles for n points, fewer
/// planes once coplanar triangles merge), with room for the thickened flat plate.
inline constexpr int kMaxHullPlanes = 4 * kMaxCables;

struct InterferenceOptions {
  /// Per-cable radius (m), m entries; pairs closer than r_i + r_j interfere.
  VecM cable_radius_m;
  /// The platform as a box in the platform frame B: centre and half extents (m).
  Vec3 box_centre_m = Vec3::Zero();
  Vec3 box_half_m = Vec3::Constant(0.1);
  /// A shell this thick inside the box's faces does not count: a cable's own platform anchor,
  /// on the box's surface, is not a crossing (m).
  double end_tolerance_m = 1e-6;
  /// The platform as a convex polytope instead of the box, when num_planes > 0: the points x of
  /// frame B with plane_normal[k] . x < plane_offset_m[k] for every k (unit outward normals).
  /// Filled by hull_interference_options.
  int num_planes = 0;
  std::array<Vec3, kMaxHullPlanes> plane_normal{};
  std::array<double, kMaxHullPlanes> plane_offset_m{};
  /// Bit j of shared_anchor[i] set: cables i and j share a frame or a platform anchor (within
  /// 1 nm) and touch by construction, so the pair is not checked. Filled by the functions below.
  std::array<std::uint16_t, kMaxCables> shared_anchor{};
};

/// Options for `robot`: every cable of radius `cable_radius_m` (<= 0: each cable's own, half
/// its diameter in the robot file), and the platform the cube of half size platform_half_size_m
/// about G.
InterferenceOptions default_interference_options(const RobotModel& robot,
                                                 double cable_radius_m = 0.0);
/// The same with the platform box the bounding box of the platform anchors in B (for robots
/// whose anchors lie inside the nominal cube).
InterferenceOptions anchor_box_interference_options(const RobotModel& robot,
                                                    double cable_radius_m = 0.0);

/// The same with the platform the convex hull of its anchors in B, the tightest solid every
/// anchor is on the surface of (any box around anchors that are not all box corners has some
/// inside it, and then their cables cross it from the start). Coplanar anchors (a flat plate)
/// give a plate 5 % of its largest anchor spread thick. Coincident anchors count once.
InterferenceOptions hull_interference_options(const RobotModel& robot, double cable_radius_m = 0.0);

/// True if the segment [p0, p1] enters the open polytope {x : n_k . x < d_k - shrink}.
bool segment_crosses_polytope(const Vec3& p0, const Vec3& p1, const InterferenceOptions& options,
                              double shrink);

struct InterferenceResult {
  int cable_cable = 0;     ///< pairs closer than the sum of their radii
  int cable_platform = 0;  ///< cables crossing the platform box
  unsigned cables = 0;     ///< bit i set if cable i is in either count
  double min_distance_m = std::numeric_limits<double>::infinity();  ///< closest checked pair
  int closest_i = -1, closest_j = -1;  ///< that pair (i < j); -1 when no pair is checked
  bool any() const { return cable_cable + cable_platform > 0; }
};

/// Checks the pose of `kd` (inverse_kinematics done at `pose`). Each cable is its free segment
/// from kd.exit to the platform anchor. Pairs marked in options.shared_anchor are not checked.
InterferenceResult check_interference(const RobotModel& robot, const Pose& pose,
                                      const KinematicsData& kd, const InterferenceOptions& options);

}  // namespace cdpr
