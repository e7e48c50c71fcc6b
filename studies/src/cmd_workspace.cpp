// `cdpr workspace`: wrench-feasible workspace scan of a robot, written as CSV; per-pose metrics,
// the total-orientation workspace, and the workspace volume (docs/MODEL.md §Workspace metrics).
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/input_limits.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/io/sim_output.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cdpr/workspace/workspace.hpp"
#include "cdpr/workspace/workspace_metrics.hpp"
#include "cdpr/workspace/workspace_volume.hpp"
#include "cli.hpp"

namespace cdpr::cli {
namespace {

// "x,y,z": three finite numbers, each the whole text between the commas, or nothing.
std::optional<Vec3> parse_vec3(const std::string& s) {
  Vec3 v;
  std::size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t comma = s.find(',', start);
    if ((k < 2) != (comma != std::string::npos)) return std::nullopt;
    const std::string token = s.substr(start, k < 2 ? comma - start : std::string::npos);
    if (!parse_finite_number(token, v[k])) return std::nullopt;
    start = comma + 1;
  }
  return v;
}

// A scan of more poses than this is refused (each pose solves a tension problem per box corner).
constexpr double kMaxPoses = 1e7;
// Volume mode: a box edge longer than this is refused (so the volumes stay finite), and so is
// a ray tolerance below this fraction of the longest ray (the bisection cannot resolve it).
constexpr double kMaxVolumeBox_m = 1e6;
constexpr double kMinToleranceFraction = 1e-12;

// "nx,ny,nz", three positive integers whose product is at most kMaxPoses, or nothing.
std::optional<std::array<int, 3>> parse_counts(const std::string& s) {
  const std::optional<Vec3> v = parse_vec3(s);
  if (!v) return std::nullopt;
  std::array<int, 3> n{};
  for (int k = 0; k < 3; ++k) {
    if (!((*v)[k] >= 1 && (*v)[k] <= kMaxPoses && (*v)[k] == std::floor((*v)[k])))
      return std::nullopt;
    n[k] = static_cast<int>((*v)[k]);
  }
  if ((*v)[0] * (*v)[1] * (*v)[2] > kMaxPoses) return std::nullopt;
  return n;
}

CLI::Validator vec3_check() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        return parse_vec3(s) ? "" : "expected x,y,z, got \"" + s + "\"";
      },
      "");
}

CLI::Validator counts_check() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        return parse_counts(s) ? ""
                               : "expected three positive integers with a product of at most "
                                 "1e7 poses, got \"" +
                                     s + "\"";
      },
      "");
}

// Through write_file_atomic (temp file in the same folder, then rename; creates the folder):
// a reader never sees a half-written file.
void write_atomically(const std::string& path, const ScanResult& scan, bool metrics) {
  std::ostringstream os;
  write_scan_csv(os, scan, metrics);
  write_file_atomic(path, os.str());
}

struct WorkspaceArgs {
  std::string robot, out, mode = "position";
  std::string lo = "-0.9,-1.9,-0.4", hi = "0.9,1.9,0.4", n = "19,39,9", rot = "0,0,0",
              pos = "0,0,0", start = "0,0,0";
  double max_angle = 0.5, force = 10, moment = 1;
  int n_rot = 11;
  bool metrics = false, box_given = false, interference_free = false;
  double char_length = 0.0;  // 0: the platform half size
  double cone_angle = 0.0;
  int cone_level = 1, cone_steps = 2;
  double resolution = 0.05, tolerance = 0.0;  // tolerance 0: resolution / 100
  int ray_level = 3;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Volume mode: grid and ray volumes of the feasible positions within the box at rotation R.
int run_volume(const WorkspaceArgs& a, const RobotModel& robot, const Vec3& lo, const Vec3& hi,
               const Mat3& R, const Vec6& half) {
  // The box, the resolution and the tolerance, before any work: each derived quantity (cell
  // counts, ray length, volumes) must come out finite, and the rays' bisection must be able
  // to reach the tolerance (a ray's length is rounded to about 2.2e-16 of itself).
  const double diagonal = (hi - lo).norm();
  if (!(diagonal > 0.0))
    throw UsageError("--lo, --hi: volume mode: expected a box of positive size, got the point " +
                     format_shortest(lo.x()) + "," + format_shortest(lo.y()) + "," +
                     format_shortest(lo.z()));
  if (!(a.resolution <= diagonal))
    throw UsageError("--resolution: expected a number in (0, " + format_shortest(diagonal) +
                     "] m (at most the box diagonal), got " + format_shortest(a.resolution));
  double cells = 1.0;
  for (int k = 0; k < 3; ++k) cells *= std::max(1.0, std::ceil((hi[k] - lo[k]) / a.resolution));
  if (!(cells <= kMaxPoses))
    throw UsageError("--resolution: expected at most 1e7 grid cells over --lo, --hi, got " +
                     format_shortest(cells) + " at " + format_shortest(a.resolution) + " m");
  const Vec3 start = *parse_vec3(a.start);
  const PointPredicate feasible = position_predicate(robot, R, half, a.interference_free);
  // Both methods measure the feasible set within the box.
  const PointPredicate inside = [&](const Vec3& p) {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all() && feasible(p);
  };
  if (!inside(start))
    throw UsageError(
        "--start: expected a feasible position inside --lo, --hi, got " + a.start +
        (a.interference_free ? " (infeasible or with interference)" : " (infeasible)"));
  // Every ray ends within the box, so this bounds them all.
  double max_radius = std::max((start - lo).norm(), (hi - start).norm()) + a.resolution;
  for (int c = 0; c < 8; ++c) {
    const Vec3 corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(),
                      (c & 4) ? hi.z() : lo.z());
    max_radius = std::max(max_radius, (corner - start).norm() + a.resolution);
  }
  const double min_tolerance = kMinToleranceFraction * max_radius;
  if (a.tolerance > 0.0 && !(a.tolerance >= min_tolerance))
    throw UsageError(
        "--tolerance: expected a number >= " + format_shortest(min_tolerance) +
        " m (1e-12 x the longest ray, " + format_shortest(std::round(max_radius * 1e3) / 1e3) +
        " m: below it the bisection cannot resolve), got " + format_shortest(a.tolerance));
  auto t0 = std::chrono::steady_clock::now();
  const GridVolume g = grid_volume(inside, lo, hi, a.resolution);
  const double t_grid = seconds_since(t0);
  RayOptions ro;
  ro.level = a.ray_level;
  ro.step_m = a.resolution;
  ro.tolerance_m = a.tolerance > 0.0 ? a.tolerance : a.resolution / 100.0;
  ro.max_radius_m = max_radius;
  t0 = std::chrono::steady_clock::now();
  const RayVolume r = ray_volume(inside, start, ro);
  const double t_ray = seconds_since(t0);
  // The checks above bound every term; a non-finite volume would be a bug, never a result.
  if (!std::isfinite(g.volume_m3) || !std::isfinite(r.volume_m3) || !std::isfinite(r.surface_m2))
    throw std::runtime_error("workspace: volume mode: a non-finite volume (grid " +
                             format_shortest(g.volume_m3) + " m^3, rays " +
                             format_shortest(r.volume_m3) + " m^3)");
  std::ostringstream os;
  os << "dir_x,dir_y,dir_z,radius_m,x_m,y_m,z_m\n";
  char buf[256];
  for (std::size_t k = 0; k < r.directions.size(); ++k) {
    const Vec3& u = r.directions[k];
    const Vec3 p = start + r.radius_m[k] * u;
    std::snprintf(buf, sizeof buf, "%.9f,%.9f,%.9f,%.6f,%.6f,%.6f,%.6f\n", u.x(), u.y(), u.z(),
                  r.radius_m[k], p.x(), p.y(), p.z());
    os << buf;
  }
  write_file_atomic(a.out, os.str());
  std::printf(
      "%s: grid volume %.4f m^3 (%ld of %ld cells of %.4g x %.4g x %.4g m, %.2f s); ray volume "
      "%.4f m^3, surface %.4f m^2 (%zu rays, icosphere level %d, step %.4g m, tolerance %.3g m, "
      "%d capped, %.2f s)\n",
      a.out.c_str(), g.volume_m3, g.inside, g.cells, g.cell_m.x(), g.cell_m.y(), g.cell_m.z(),
      t_grid, r.volume_m3, r.surface_m2, r.directions.size(), ro.level, ro.step_m, ro.tolerance_m,
      r.capped, t_ray);
  return 0;
}

int run_workspace(const WorkspaceArgs& a) {
  Vec3 lo = *parse_vec3(a.lo), hi = *parse_vec3(a.hi);
  for (int k = 0; k < 3; ++k)
    if (lo[k] > hi[k])
      throw UsageError(std::string("--lo, --hi: expected lo <= hi on each axis, got ") + "xyz"[k] +
                       " from " + format_shortest(lo[k]) + " to " + format_shortest(hi[k]));
  // A grid's volume (and its cells') must be finite: a box edge of at most 1e6 m.
  if (a.mode != "orientation")
    for (int k = 0; k < 3; ++k)
      if (!(hi[k] - lo[k] <= kMaxVolumeBox_m))
        throw UsageError(std::string("--lo, --hi: expected a box at most 1e6 m on each axis, "
                                     "got ") +
                         "xyz"[k] + " from " + format_shortest(lo[k]) + " to " +
                         format_shortest(hi[k]));
  // Before the robot is loaded and scanned: an unwritable --out is refused in milliseconds.
  prepare_output("--out", a.out, OutputKind::File);
  const RobotModel robot = load_robot(a.robot);
  if (a.mode == "volume" && !a.box_given) {  // default box: the frame
    hi = robot.params().frame_half_extent_m;
    lo = -hi;
  }
  Vec6 half;
  half << a.force, a.force, a.force, a.moment, a.moment, a.moment;
  ScanOptions so;
  so.metrics = a.metrics;
  so.metric.characteristic_length_m = a.char_length;
  ScanResult scan;
  // The validators have checked every text, so the parses below succeed.
  const Mat3 R = exp_so3(*parse_vec3(a.rot));
  if (a.mode == "volume") return run_volume(a, robot, lo, hi, R, half);
  if (a.mode == "position") {
    scan = scan_positions(robot, lo, hi, *parse_counts(a.n), R, half, so);
  } else if (a.mode == "total-orientation") {
    ConeSampling cone;
    cone.half_angle_rad = a.cone_angle;
    cone.axis_level = a.cone_level;
    cone.angle_steps = a.cone_steps;
    scan = scan_total_orientation(robot, lo, hi, *parse_counts(a.n), R, cone, half);
  } else {
    scan = scan_orientations(robot, *parse_vec3(a.pos), a.max_angle, a.n_rot, half, so);
  }
  write_atomically(a.out, scan, a.metrics && a.mode != "total-orientation");
  std::printf("%s: %zu poses, feasible fraction %.4f", a.out.c_str(), scan.rows.size(),
              scan.feasible_fraction);
  if (a.mode != "orientation") std::printf(", feasible volume %.4f m^3", scan.feasible_volume_m3);
  if (a.mode == "total-orientation") {
    ConeSampling cone;
    cone.half_angle_rad = a.cone_angle;
    cone.axis_level = a.cone_level;
    cone.angle_steps = a.cone_steps;
    std::printf(" (cone %.4g rad: %zu rotations, axes %.4g rad apart at most)", a.cone_angle,
                cone_rotations(R, cone).size(), max_edge_angle(icosphere(a.cone_level)));
  }
  std::printf("\n");
  return 0;
}

Action configure(CLI::App& app) {
  auto a = std::make_shared<WorkspaceArgs>();
  app.add_option("ROBOT.json", a->robot, "robot file")->required()->check(CLI::ExistingFile);
  app.add_option("--out", a->out, "output CSV (written to a temporary file, then renamed)")
      ->required()
      ->type_name("FILE");
  app.add_option("--mode", a->mode,
                 "position (grid over positions) or orientation (over rotation vectors)")
      ->type_name("MODE")
      ->check(one_of({"position", "orientation", "total-orientation", "volume"}));
  auto* lo = app.add_option("--lo", a->lo,
                            "position grid lower corner (m; volume mode: default the frame's)")
                 ->type_name("X,Y,Z")
                 ->check(vec3_check());
  auto* hi = app.add_option("--hi", a->hi, "position grid upper corner (m)")
                 ->type_name("X,Y,Z")
                 ->check(vec3_check());
  app.add_option("--n", a->n, "position grid points per axis")
      ->type_name("NX,NY,NZ")
      ->check(counts_check());
  app.add_option("--rot", a->rot, "fixed rotation vector for position scans (rad)")
      ->type_name("RX,RY,RZ")
      ->check(vec3_check());
  app.add_option("--pos", a->pos, "fixed position for orientation scans (m)")
      ->type_name("X,Y,Z")
      ->check(vec3_check());
  app.add_option("--max-angle", a->max_angle,
                 "orientation grid half range per rotation-vector axis")
      ->type_name("RAD")
      ->check(number(Bound::NonNegative));
  app.add_option("--n-rot", a->n_rot, "orientation grid points per axis (215^3 < 1e7 poses)")
      ->type_name("N")
      ->check(integer(1, 215));
  app.add_option("--force", a->force, "disturbance force half range per axis")
      ->type_name("N")
      ->check(number(Bound::NonNegative));
  app.add_option("--moment", a->moment, "disturbance moment half range per axis")
      ->type_name("NM")
      ->check(number(Bound::NonNegative));
  app.add_flag("--metrics", a->metrics,
               "position and orientation modes: add the columns lengths_ok, interference, "
               "cable_cable, cable_platform, capacity_margin_N, tension_factor, cond_W");
  app.add_option("--char-length", a->char_length,
                 "length that turns moments into forces in capacity_margin_N and cond_W "
                 "(default: the platform half size)")
      ->type_name("M")
      ->check(number(Bound::Positive));
  app.add_option("--cone-angle", a->cone_angle,
                 "total-orientation mode: every rotation up to this angle about any axis")
      ->type_name("RAD")
      ->check(number(Bound::NonNegative));
  app.add_option("--cone-level", a->cone_level,
                 "total-orientation mode: axes from the icosphere of this many subdivisions "
                 "(12, 42, 162, 642 axes)")
      ->type_name("N")
      ->check(integer(0, 3));
  app.add_option("--cone-steps", a->cone_steps, "total-orientation mode: angles per axis")
      ->type_name("N")
      ->check(integer(1, 20));
  app.add_option("--start", a->start, "volume mode: feasible start position of the rays (m)")
      ->type_name("X,Y,Z")
      ->check(vec3_check());
  app.add_option("--resolution", a->resolution,
                 "volume mode: grid cell size and ray step (m), at most the box diagonal and "
                 "1e7 cells")
      ->type_name("M")
      ->check(number(Bound::Positive));
  app.add_option("--tolerance", a->tolerance,
                 "volume mode: bisection tolerance of the rays, >= 1e-12 x the longest ray "
                 "(default resolution / 100)")
      ->type_name("M")
      ->check(number(Bound::Positive));
  app.add_option("--ray-level", a->ray_level,
                 "volume mode: rays along the icosphere of this many subdivisions (10 4^N + 2)")
      ->type_name("N")
      ->check(integer(0, 6));
  app.add_flag("--interference-free", a->interference_free,
               "volume mode: a position with interference is not in the workspace");
  return [a, lo, hi] {
    a->box_given = lo->count() + hi->count() > 0;
    return run_workspace(*a);
  };
}

const CommandRegistrar reg(
    {"workspace", "scan the wrench-feasible workspace and write a CSV",
     "cdpr workspace ROBOT.json --out FILE.csv "
     "[--mode position|orientation|total-orientation|volume] [options]",
     "A pose is feasible if every wrench gravity + d, |d| within the disturbance box\n"
     "(--force on each force axis, --moment on each moment axis), is produced with tensions\n"
     "in each cable's [t_min, t_max] and every cable length is within its limits; margin_N is\n"
     "the minimum tension slack over the box.\n"
     "Columns: x_m,y_m,z_m,rx_rad,ry_rad,rz_rad,full_rank,wrench_closure,feasible,margin_N\n"
     "(and the --metrics columns). total-orientation: a position of the grid is feasible if\n"
     "every rotation of the cone (--cone-angle) about --rot is. volume: grid and ray volumes\n"
     "of the feasible positions in the box at --rot; --out gets the rays' boundary points.",
     configure});

}  // namespace
}  // namespace cdpr::cli
