// Workspace volume and surface (docs/MODEL.md §Workspace metrics), generic over a position
// predicate so that the routines can be checked on analytic sets:
// - grid: the fraction of cell centres inside times the box volume (error O(h) at the boundary);
// - ray: from a start point inside, along the vertices of a subdivided icosahedron, march out in
//   steps and bisect to the first exit; the boundary points over the icosphere's triangles form
//   a polyhedron star-shaped about the start, whose volume (sum of the tetrahedra) and surface
//   (sum of the triangles) converge as O(h^2) in the triangle size h for a smooth star-shaped set.
//   A set that is not star-shaped about the start is measured up to its first exit on each ray.
#pragma once

#include <array>
#include <functional>
#include <vector>

#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/types.hpp"

namespace cdpr {

/// Unit icosahedron subdivided `level` times (each triangle into 4, new vertices projected onto
/// the sphere): 10 4^level + 2 vertices, 20 4^level triangles, counter-clockwise seen from
/// outside. Deterministic.
struct Icosphere {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};
Icosphere icosphere(int level);
/// Largest angle between the two ends of an edge (rad): every direction is within this angle of
/// a vertex.
double max_edge_angle(const Icosphere& s);

/// Must be callable from several threads at once.
using PointPredicate = std::function<bool(const Vec3&)>;

struct GridVolume {
  double volume_m3 = 0.0;
  long cells = 0, inside = 0;
  Vec3 cell_m = Vec3::Zero();  ///< cell size per axis (<= the resolution)
};
/// Cells of size <= h per axis over [lo, hi], the predicate at each centre. Parallel (OpenMP).
GridVolume grid_volume(const PointPredicate& inside, const Vec3& lo_m, const Vec3& hi_m,
                       double resolution_m);

struct RayOptions {
  int level = 3;         ///< icosphere subdivisions (642 rays at 3)
  double step_m = 0.05;  ///< march step: exits closer than this to a previous one may be missed
  double max_radius_m = 10.0;  ///< rays stop here (counted in RayVolume::capped)
  double tolerance_m = 1e-4;   ///< bisection stops when the bracket is this narrow (or
                               ///< after 200 halvings: a tolerance below rounding ends too)
};

struct RayVolume {
  Vec3 start = Vec3::Zero();
  std::vector<Vec3> directions;               ///< unit
  std::vector<double> radius_m;               ///< distance to the boundary along each direction
  std::vector<std::array<int, 3>> triangles;  ///< of the icosphere
  double volume_m3 = 0.0, surface_m2 = 0.0;
  int capped = 0;  ///< rays that reached max_radius_m without leaving the set
};
/// Throws std::invalid_argument if the start is not inside or an option is out of range.
/// Parallel over rays (OpenMP), deterministic.
RayVolume ray_volume(const PointPredicate& inside, const Vec3& start_m, const RayOptions& options);

/// Position predicate of a robot: the pose (p, R) is feasible (feasible_by_capacity with the
/// disturbance box: evaluate_pose's verdict, faster) and, if `interference_free`, free of
/// interference (workspace_interference_options). Thread-safe.
PointPredicate position_predicate(const RobotModel& robot, const Mat3& R_world_platform,
                                  const Vec6& disturbance_half_range,
                                  bool interference_free = false);

}  // namespace cdpr
