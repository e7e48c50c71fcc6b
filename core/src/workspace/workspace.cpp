#include "cdpr/workspace/workspace.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>

#include "cdpr/io/progress.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "cdpr/workspace/workspace_metrics.hpp"
#include "cdpr/workspace/workspace_volume.hpp"

namespace cdpr {
namespace {

constexpr double kNoMargin = -std::numeric_limits<double>::infinity();

double axis_value(double lo, double hi, int n, int k) {
  return n <= 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * k / (n - 1);
}

void summarise(ScanResult& s) {
  int feasible = 0;
  for (const auto& r : s.rows) feasible += r.capability.feasible ? 1 : 0;
  s.feasible_fraction =
      s.rows.empty() ? 0.0 : static_cast<double>(feasible) / static_cast<double>(s.rows.size());
}

void evaluate_rows(const RobotModel& robot, const Vec6& half_range, const ScanOptions& options,
                   std::vector<ScanRow>& rows) {
  const long n = static_cast<long>(rows.size());
  const InterferenceOptions io = workspace_interference_options(robot);
  std::atomic<long> done{0};
#pragma omp parallel
  {
    KinematicsData kd(robot);  // per-thread scratch
#pragma omp for schedule(dynamic, 16)
    for (long k = 0; k < n; ++k) {
      ScanRow& r = rows[static_cast<std::size_t>(k)];
      if (options.metrics)
        r.metrics =
            evaluate_pose_metrics(robot, r.pose, half_range, io, options.metric, kd, r.capability);
      else
        r.capability = evaluate_pose(robot, r.pose, half_range, kd);
      report_progress(static_cast<double>(++done), static_cast<double>(n));
    }
  }
}

std::vector<ScanRow> position_rows(const Vec3& lo_m, const Vec3& hi_m,
                                   const std::array<int, 3>& counts, const Mat3& R) {
  for (int k = 0; k < 3; ++k)
    if (counts[static_cast<std::size_t>(k)] < 1)
      throw std::invalid_argument("scan_positions: counts must be >= 1");
  std::vector<ScanRow> rows;
  const Vec3 rv = log_so3(R);
  for (int iz = 0; iz < counts[2]; ++iz)
    for (int iy = 0; iy < counts[1]; ++iy)
      for (int ix = 0; ix < counts[0]; ++ix) {
        ScanRow r;
        r.pose.p_world = Vec3(axis_value(lo_m.x(), hi_m.x(), counts[0], ix),
                              axis_value(lo_m.y(), hi_m.y(), counts[1], iy),
                              axis_value(lo_m.z(), hi_m.z(), counts[2], iz));
        r.pose.R_world_platform = R;
        r.rotation_vector_rad = rv;
        rows.push_back(r);
      }
  return rows;
}

}  // namespace

WrenchSet gravity_wrench_set(const RobotModel& robot, const Mat3& R_world_platform,
                             const Vec6& disturbance_half_range) {
  WrenchSet s;
  s.nominal = robot.gravity_wrench(R_world_platform);
  s.half_range = disturbance_half_range.cwiseAbs();
  return s;
}

bool wrench_closure(const Mat6M& W) {
  // A strictly positive null vector can be scaled into (0, 1]: closure <=> W t = 0 has a
  // solution with all t_i >= s > 0 in [0, 1], i.e. a positive slack for F = 0 and bounds [0, 1].
  return tension_slack(W, Vec6::Zero(),
                       TensionBounds::uniform(static_cast<int>(W.cols()), 0.0, 1.0)) > 1e-12;
}

double wrench_set_margin(const Mat6M& W, const WrenchSet& set, const TensionBounds& bounds) {
  detail::WFactor f;
  VecM t0;
  if (!detail::factor_w(W, f, true, &set.nominal, &t0) || f.r < 1 || f.r > 4) return kNoMargin;
  double margin = std::numeric_limits<double>::infinity();
  VecM td, base;
  Vec6 lam;
  for (int v = 0; v < 64; ++v) {
    Vec6 d;
    for (int k = 0; k < 6; ++k) d[k] = ((v >> k) & 1) ? set.half_range[k] : -set.half_range[k];
    detail::min_norm_solution(f, d, td);  // W^+ is linear: W^+ (F + d) = t0 + W^+ d
    base = t0 + td;
    margin = std::min(margin, detail::max_uniform_slack(base, f.N, f.r, bounds, lam));
  }
  return margin;
}

PoseCapability evaluate_pose(const RobotModel& robot, const Pose& pose,
                             const Vec6& disturbance_half_range, KinematicsData& kd) {
  PoseCapability c;
  inverse_kinematics(robot, pose, kd);
  const Mat6M W = structure_matrix(kd);
  detail::WFactor f;
  c.full_rank = detail::factor_w(W, f, false);
  if (!c.full_rank) {
    c.margin_N = kNoMargin;
    return c;
  }
  c.cables_outside_length = cables_outside_length_limits(robot, kd.L);
  c.wrench_closure = wrench_closure(W);
  const WrenchSet set = gravity_wrench_set(robot, pose.R_world_platform, disturbance_half_range);
  c.margin_N = wrench_set_margin(W, set, robot.tension_bounds());
  c.feasible = c.margin_N >= 0.0 && c.cables_outside_length == 0;
  return c;
}

int cables_outside_length_limits(const RobotModel& robot, const VecM& L) {
  int n = 0;
  for (int i = 0; i < robot.num_cables(); ++i)
    n += (L[i] < robot.length_min_m()[i] || L[i] > robot.length_max_m()[i]) ? 1 : 0;
  return n;
}

std::vector<Mat3> cone_rotations(const Mat3& R0, const ConeSampling& cone) {
  if (!(cone.half_angle_rad >= 0.0) || cone.angle_steps < 1)
    throw std::invalid_argument("cone_rotations: half angle must be >= 0 and steps >= 1");
  std::vector<Mat3> out{R0};
  if (cone.half_angle_rad == 0.0) return out;
  const Icosphere s = icosphere(cone.axis_level);
  for (const Vec3& u : s.vertices)
    for (int k = 1; k <= cone.angle_steps; ++k)
      out.push_back(R0 * exp_so3(u * (cone.half_angle_rad * k / cone.angle_steps)));
  return out;
}

ScanResult scan_positions(const RobotModel& robot, const Vec3& lo_m, const Vec3& hi_m,
                          const std::array<int, 3>& counts, const Mat3& R_world_platform,
                          const Vec6& disturbance_half_range, const ScanOptions& options) {
  ScanResult s;
  s.rows = position_rows(lo_m, hi_m, counts, R_world_platform);
  evaluate_rows(robot, disturbance_half_range, options, s.rows);
  summarise(s);
  s.feasible_volume_m3 = s.feasible_fraction * (hi_m - lo_m).cwiseAbs().prod();
  return s;
}

ScanResult scan_total_orientation(const RobotModel& robot, const Vec3& lo_m, const Vec3& hi_m,
                                  const std::array<int, 3>& counts, const Mat3& R_world_platform,
                                  const ConeSampling& cone, const Vec6& disturbance_half_range) {
  ScanResult s;
  s.rows = position_rows(lo_m, hi_m, counts, R_world_platform);
  const std::vector<Mat3> rotations = cone_rotations(R_world_platform, cone);
  const double L = characteristic_length(robot, MetricOptions{});
  const long n = static_cast<long>(s.rows.size());
  std::atomic<long> done{0};
#pragma omp parallel
  {
    KinematicsData kd(robot);
#pragma omp for schedule(dynamic, 4)
    for (long k = 0; k < n; ++k) {
      ScanRow& r = s.rows[static_cast<std::size_t>(k)];
      // Feasibility by the capacity margin (the tension LP of evaluate_pose at every rotation of
      // the cone would cost 700 times more); rank and closure at the cone's centre.
      PoseCapability all = evaluate_pose(robot, r.pose, disturbance_half_range, kd);
      all.feasible = true;
      all.margin_N = std::numeric_limits<double>::infinity();
      for (const Mat3& R : rotations) {
        Pose x = r.pose;
        x.R_world_platform = R;
        double s_cap = 0.0;
        all.feasible =
            feasible_by_capacity(robot, x, disturbance_half_range, L, kd, &s_cap) && all.feasible;
        all.margin_N = std::min(all.margin_N, s_cap);
        all.cables_outside_length =
            std::max(all.cables_outside_length, cables_outside_length_limits(robot, kd.L));
      }
      report_progress(static_cast<double>(++done), static_cast<double>(n));
      r.capability = all;
    }
  }
  summarise(s);
  s.feasible_volume_m3 = s.feasible_fraction * (hi_m - lo_m).cwiseAbs().prod();
  return s;
}

ScanResult scan_orientations(const RobotModel& robot, const Vec3& p_world_m, double max_angle_rad,
                             int n_per_axis, const Vec6& disturbance_half_range,
                             const ScanOptions& options) {
  if (n_per_axis < 1) throw std::invalid_argument("scan_orientations: n_per_axis must be >= 1");
  ScanResult s;
  const double a = std::abs(max_angle_rad);
  for (int iz = 0; iz < n_per_axis; ++iz)
    for (int iy = 0; iy < n_per_axis; ++iy)
      for (int ix = 0; ix < n_per_axis; ++ix) {
        ScanRow r;
        r.rotation_vector_rad =
            Vec3(axis_value(-a, a, n_per_axis, ix), axis_value(-a, a, n_per_axis, iy),
                 axis_value(-a, a, n_per_axis, iz));
        r.pose.p_world = p_world_m;
        r.pose.R_world_platform = exp_so3(r.rotation_vector_rad);
        s.rows.push_back(r);
      }
  evaluate_rows(robot, disturbance_half_range, options, s.rows);
  summarise(s);
  return s;
}

void write_scan_csv(std::ostream& os, const ScanResult& scan, bool metrics) {
  os << "x_m,y_m,z_m,rx_rad,ry_rad,rz_rad,full_rank,wrench_closure,feasible,margin_N";
  os << (metrics ? ",lengths_ok,interference,cable_cable,cable_platform,capacity_margin_N,"
                   "tension_factor,cond_W\n"
                 : "\n");
  char buf[256];
  for (const auto& r : scan.rows) {
    const Vec3& p = r.pose.p_world;
    const Vec3& q = r.rotation_vector_rad;
    const PoseCapability& c = r.capability;
    std::snprintf(buf, sizeof buf, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%d,%d,%.6g\n", p.x(), p.y(),
                  p.z(), q.x(), q.y(), q.z(), c.full_rank ? 1 : 0, c.wrench_closure ? 1 : 0,
                  c.feasible ? 1 : 0, c.margin_N);
    if (metrics) {
      const PoseMetrics& pm = r.metrics;
      buf[std::strlen(buf) - 1] = '\0';  // drop the newline
      os << buf;
      std::snprintf(buf, sizeof buf, ",%d,%d,%d,%d,%.6g,%.6g,%.6g\n",
                    c.cables_outside_length == 0 ? 1 : 0, pm.interference.any() ? 1 : 0,
                    pm.interference.cable_cable, pm.interference.cable_platform,
                    pm.capacity_margin_N, pm.tension_factor, pm.cond_W);
    }
    os << buf;
  }
}

std::vector<Pose> random_feasible_poses(const RobotModel& robot, int n, std::uint64_t seed,
                                        const Vec3& lo_m, const Vec3& hi_m, double max_angle_rad,
                                        const Vec6& disturbance_half_range) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  KinematicsData kd(robot);
  std::vector<Pose> out;
  const long max_draws = 1000L * std::max(n, 1);
  for (long draw = 0; draw < max_draws && static_cast<int>(out.size()) < n; ++draw) {
    Pose x;
    for (int k = 0; k < 3; ++k) x.p_world[k] = lo_m[k] + (hi_m[k] - lo_m[k]) * u01(rng);
    Vec3 axis(gauss(rng), gauss(rng), gauss(rng));
    if (axis.norm() < 1e-9) axis = Vec3::UnitZ();
    x.R_world_platform = exp_so3(axis.normalized() * (max_angle_rad * u01(rng)));
    if (evaluate_pose(robot, x, disturbance_half_range, kd).feasible) out.push_back(x);
  }
  if (static_cast<int>(out.size()) < n)
    throw std::runtime_error("random_feasible_poses: found only " + std::to_string(out.size()) +
                             " feasible poses of " + std::to_string(n) + " in " +
                             std::to_string(max_draws) + " draws");
  return out;
}

}  // namespace cdpr
