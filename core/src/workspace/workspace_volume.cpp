#include "cdpr/workspace/workspace_volume.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "cdpr/io/progress.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/workspace/workspace.hpp"
#include "cdpr/workspace/workspace_metrics.hpp"

namespace cdpr {

namespace {
constexpr int kMaxBisections = 200;  // per ray: far past any tolerance a double can resolve
}  // namespace

Icosphere icosphere(int level) {
  if (level < 0 || level > 7) throw std::invalid_argument("icosphere: level must be in 0..7");
  const double t = 0.5 * (1.0 + std::sqrt(5.0));
  Icosphere s;
  s.vertices = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (Vec3& v : s.vertices) v.normalize();
  s.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;  // edge (lo, hi) -> its new vertex
    auto midpoint = [&](int a, int b) {
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      s.vertices.push_back(
          (s.vertices[static_cast<std::size_t>(a)] + s.vertices[static_cast<std::size_t>(b)])
              .normalized());
      const int k = static_cast<int>(s.vertices.size()) - 1;
      mid.emplace(key, k);
      return k;
    };
    std::vector<std::array<int, 3>> next;
    next.reserve(4 * s.triangles.size());
    for (const auto& tri : s.triangles) {
      const int a = tri[0], b = tri[1], c = tri[2];
      const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.push_back({a, ab, ca});
      next.push_back({b, bc, ab});
      next.push_back({c, ca, bc});
      next.push_back({ab, bc, ca});
    }
    s.triangles = std::move(next);
  }
  // Orientation: counter-clockwise seen from outside (positive tetrahedra about the centre).
  for (auto& tri : s.triangles) {
    const Vec3 &a = s.vertices[static_cast<std::size_t>(tri[0])],
               &b = s.vertices[static_cast<std::size_t>(tri[1])],
               &c = s.vertices[static_cast<std::size_t>(tri[2])];
    if (a.dot(b.cross(c)) < 0.0) std::swap(tri[1], tri[2]);
  }
  return s;
}

double max_edge_angle(const Icosphere& s) {
  double worst = 0.0;
  for (const auto& tri : s.triangles)
    for (int k = 0; k < 3; ++k) {
      const Vec3& a = s.vertices[static_cast<std::size_t>(tri[static_cast<std::size_t>(k)])];
      const Vec3& b =
          s.vertices[static_cast<std::size_t>(tri[static_cast<std::size_t>((k + 1) % 3)])];
      worst = std::max(worst, std::atan2(a.cross(b).norm(), a.dot(b)));
    }
  return worst;
}

GridVolume grid_volume(const PointPredicate& inside, const Vec3& lo_m, const Vec3& hi_m,
                       double resolution_m) {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m))
    throw std::invalid_argument("grid_volume: resolution must be > 0");
  GridVolume g;
  std::array<long, 3> n{};
  for (int k = 0; k < 3; ++k) {
    const double w = hi_m[k] - lo_m[k];
    if (!(w >= 0.0)) throw std::invalid_argument("grid_volume: expected lo <= hi");
    n[static_cast<std::size_t>(k)] =
        std::max(1L, static_cast<long>(std::ceil(w / resolution_m - 1e-9)));
    g.cell_m[k] = w / static_cast<double>(n[static_cast<std::size_t>(k)]);
  }
  const double cells =
      static_cast<double>(n[0]) * static_cast<double>(n[1]) * static_cast<double>(n[2]);
  if (cells > 1e8) throw std::invalid_argument("grid_volume: more than 1e8 cells");
  g.cells = n[0] * n[1] * n[2];
  long count = 0;
  std::atomic<long> done{0};
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : count)
  for (long idx = 0; idx < g.cells; ++idx) {
    report_progress(static_cast<double>(++done), static_cast<double>(g.cells));
    const long ix = idx % n[0], iy = (idx / n[0]) % n[1], iz = idx / (n[0] * n[1]);
    const Vec3 p(lo_m.x() + (static_cast<double>(ix) + 0.5) * g.cell_m.x(),
                 lo_m.y() + (static_cast<double>(iy) + 0.5) * g.cell_m.y(),
                 lo_m.z() + (static_cast<double>(iz) + 0.5) * g.cell_m.z());
    count += inside(p) ? 1 : 0;
  }
  g.inside = count;
  g.volume_m3 = static_cast<double>(count) * g.cell_m.prod();
  return g;
}

RayVolume ray_volume(const PointPredicate& inside, const Vec3& start_m, const RayOptions& o) {
  if (!(o.step_m > 0.0) || !(o.max_radius_m > 0.0) || !(o.tolerance_m > 0.0))
    throw std::invalid_argument("ray_volume: step, max radius and tolerance must be > 0");
  if (!inside(start_m)) throw std::invalid_argument("ray_volume: the start point is not inside");
  const Icosphere s = icosphere(o.level);
  RayVolume r;
  r.start = start_m;
  r.directions = s.vertices;
  r.triangles = s.triangles;
  const long n = static_cast<long>(s.vertices.size());
  r.radius_m.assign(static_cast<std::size_t>(n), 0.0);
  int capped = 0;
  std::atomic<long> done{0};
#pragma omp parallel for schedule(dynamic, 4) reduction(+ : capped)
  for (long k = 0; k < n; ++k) {
    report_progress(static_cast<double>(done++), static_cast<double>(n));
    const Vec3& u = s.vertices[static_cast<std::size_t>(k)];
    double t_in = 0.0, t_out = -1.0;
    while (t_in < o.max_radius_m) {
      const double t = std::min(t_in + o.step_m, o.max_radius_m);
      if (!inside(start_m + t * u)) {
        t_out = t;
        break;
      }
      t_in = t;
    }
    if (t_out < 0.0) {
      ++capped;
      r.radius_m[static_cast<std::size_t>(k)] = o.max_radius_m;
      continue;
    }
    // Capped: below the rounding of t the midpoint stops moving and the bracket stops
    // shrinking, so a tolerance under it (0, 1e-300) would loop forever. 200 halvings take
    // any double bracket down to its rounding.
    for (int it = 0; it < kMaxBisections && t_out - t_in > o.tolerance_m; ++it) {
      const double mid = 0.5 * (t_in + t_out);
      (inside(start_m + mid * u) ? t_in : t_out) = mid;
    }
    r.radius_m[static_cast<std::size_t>(k)] = 0.5 * (t_in + t_out);
  }
  r.capped = capped;
  for (const auto& tri : r.triangles) {
    const Vec3 a = r.radius_m[static_cast<std::size_t>(tri[0])] *
                   r.directions[static_cast<std::size_t>(tri[0])];
    const Vec3 b = r.radius_m[static_cast<std::size_t>(tri[1])] *
                   r.directions[static_cast<std::size_t>(tri[1])];
    const Vec3 c = r.radius_m[static_cast<std::size_t>(tri[2])] *
                   r.directions[static_cast<std::size_t>(tri[2])];
    r.volume_m3 += a.dot(b.cross(c)) / 6.0;  // tetrahedron (start, a, b, c)
    r.surface_m2 += 0.5 * (b - a).cross(c - a).norm();
  }
  return r;
}

PointPredicate position_predicate(const RobotModel& robot, const Mat3& R_world_platform,
                                  const Vec6& disturbance_half_range, bool interference_free) {
  const InterferenceOptions io = workspace_interference_options(robot);
  const double L = characteristic_length(robot, MetricOptions{});  // the sign does not depend on it
  return
      [&robot, R_world_platform, disturbance_half_range, interference_free, io, L](const Vec3& p) {
        KinematicsData kd(robot);  // fixed-capacity, no heap
        Pose x;
        x.p_world = p;
        x.R_world_platform = R_world_platform;
        if (!feasible_by_capacity(robot, x, disturbance_half_range, L, kd)) return false;
        return !interference_free || !check_interference(robot, x, kd, io).any();
      };
}

}  // namespace cdpr
