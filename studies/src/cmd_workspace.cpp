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
#include "cdpr/io/progress.hpp"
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
// The default disturbance box (default_wrench_box).
constexpr double kDefaultForceFractionOfWeight = 0.1;
constexpr double kDefaultMomentArm_m = 0.1;

// Counts per axis that fit kMaxPoses, changed as little as can be: every count capped at the
// largest C with prod min(n_k, C) <= kMaxPoses, so the largest counts come down first
// ("300,300,300": use 215,215,215; "10,10,200000": use 10,10,100000).
std::array<double, 3> counts_that_fit(const Vec3& n) {
  const auto capped = [&](double c) {
    return std::min(n[0], c) * std::min(n[1], c) * std::min(n[2], c);
  };
  double lo = 1.0, hi = n.maxCoeff();  // capped(lo) <= kMaxPoses < capped(hi)
  while (hi - lo > 1.0) {
    const double mid = std::floor(0.5 * (lo + hi));
    (capped(mid) <= kMaxPoses ? lo : hi) = mid;
  }
  return {std::min(n[0], lo), std::min(n[1], lo), std::min(n[2], lo)};
}

// The grid cells of volume mode over a box of edges `e` at cell size r.
double grid_cells(const Vec3& e, double r) {
  double cells = 1.0;
  for (int k = 0; k < 3; ++k) cells *= std::max(1.0, std::ceil(e[k] / r));
  return cells;
}

// The finest cell size of two significant digits at or above `r` whose grid fits kMaxPoses
// ("use 0.06 or coarser").
double coarser_resolution(const Vec3& e, double r) {
  double t = std::max(r, std::cbrt(e[0] * e[1] * e[2] / kMaxPoses));
  for (int i = 0; i < 1000; ++i) {
    // In units of the second digit, 10^p; dividing by 10^-p (exact) keeps 0.0094 printing so.
    const double p = std::floor(std::log10(t)) - 1.0;
    const double scale = std::pow(10.0, std::abs(p));
    const double digits = std::ceil((p < 0 ? t * scale : t / scale) * (1.0 - 1e-12));
    const double c = p < 0 ? digits / scale : digits * scale;
    if (grid_cells(e, c) <= kMaxPoses) return c;
    t = p < 0 ? (digits + 1.0) / scale : (digits + 1.0) * scale;
  }
  return t;
}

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
        if (parse_counts(s)) return "";
        std::string why =
            "expected three positive integers with a product of at most 1e7 poses, "
            "got \"" +
            s + "\"";
        // Integers that are too many: the nearest counts that fit.
        const std::optional<Vec3> v = parse_vec3(s);
        if (v && v->minCoeff() >= 1.0 && *v == v->array().floor().matrix()) {
          const std::array<double, 3> c = counts_that_fit(*v);
          const auto count = [](double x) { return std::to_string(static_cast<long>(x)); };
          why += " (" + format_shortest((*v)[0] * (*v)[1] * (*v)[2]) + " poses): use " +
                 count(c[0]) + "," + count(c[1]) + "," + count(c[2]) + " or fewer";
        }
        return why;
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
  // lo, hi empty: from the robot file (default_box); force, moment < 0: from its weight
  // (default_wrench_box).
  std::string lo, hi, n = "19,39,9", rot = "0,0,0", pos = "0,0,0", start = "0,0,0";
  double max_angle = 0.5, force = -1.0, moment = -1.0;
  int n_rot = 11;
  bool metrics = false, interference_free = false, quiet = false;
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
  const double cells = grid_cells(hi - lo, a.resolution);
  if (!(cells <= kMaxPoses))
    throw UsageError("--resolution: expected at most 1e7 grid cells over --lo, --hi, got " +
                     format_shortest(cells) + " at " + format_shortest(a.resolution) + " m: use " +
                     format_shortest(coarser_resolution(hi - lo, a.resolution)) + " or coarser");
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
  const GridVolume g = [&] {
    Progress bar("workspace grid");
    const ProgressScope scope(a.quiet ? nullptr : &bar);
    GridVolume v = grid_volume(inside, lo, hi, a.resolution);
    if (!a.quiet) bar.finish();
    return v;
  }();
  const double t_grid = seconds_since(t0);
  RayOptions ro;
  ro.level = a.ray_level;
  ro.step_m = a.resolution;
  ro.tolerance_m = a.tolerance > 0.0 ? a.tolerance : a.resolution / 100.0;
  ro.max_radius_m = max_radius;
  t0 = std::chrono::steady_clock::now();
  const RayVolume r = [&] {
    Progress bar("workspace rays");
    const ProgressScope scope(a.quiet ? nullptr : &bar);
    RayVolume v = ray_volume(inside, start, ro);
    if (!a.quiet) bar.finish();
    return v;
  }();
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

// The default position box, from the robot file: the frame's half sizes less the platform's
// half size on each axis (where the platform's centre can go without the platform leaving the
// frame, at R = I, to the platform's half size), at least 0; in volume mode the frame itself
// (the volume within the frame).
Vec3 default_box_half(const RobotModel& robot, bool volume) {
  const RobotParams& p = robot.params();
  if (volume) return p.frame_half_extent_m;
  return (p.frame_half_extent_m.array() - p.platform_half_size_m).max(0.0).matrix();
}

// The default disturbance box, relative to the platform's weight (so a 1 kg and a 100 kg
// platform are judged alike): 10 % of m |g| on each force axis, and that force at a 0.1 m lever
// arm on each moment axis. Not the platform's half size as the arm: at ACROBOT's 0.354 m its
// home pose is infeasible (scripts/robot_workspace.sh uses the same box).
std::array<double, 2> default_wrench_box(const RobotModel& robot) {
  const double force =
      kDefaultForceFractionOfWeight * robot.mass_kg() * robot.params().gravity_m_s2.norm();
  return {force, force * kDefaultMomentArm_m};
}

int run_workspace(const WorkspaceArgs& a) {
  // Before the robot is loaded and scanned: an unwritable --out is refused in milliseconds.
  prepare_output("--out", a.out, OutputKind::File);
  const RobotModel robot = load_robot(a.robot);
  const Vec3 box = default_box_half(robot, a.mode == "volume");
  const Vec3 lo = a.lo.empty() ? Vec3(-box) : *parse_vec3(a.lo);
  const Vec3 hi = a.hi.empty() ? box : *parse_vec3(a.hi);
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
  const std::array<double, 2> wrench = default_wrench_box(robot);
  const double force = a.force >= 0.0 ? a.force : wrench[0];
  const double moment = a.moment >= 0.0 ? a.moment : wrench[1];
  Vec6 half;
  half << force, force, force, moment, moment, moment;
  ScanOptions so;
  so.metrics = a.metrics;
  so.metric.characteristic_length_m = a.char_length;
  ScanResult scan;
  // The validators have checked every text, so the parses below succeed.
  const Mat3 R = exp_so3(*parse_vec3(a.rot));
  if (a.mode == "volume") return run_volume(a, robot, lo, hi, R, half);
  Progress bar("workspace");
  std::optional<ProgressScope> scope;
  if (!a.quiet) scope.emplace(&bar);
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
  if (scope) {
    bar.finish();
    scope.reset();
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
  app.add_option("--lo", a->lo,
                 "position grid lower corner (m); default minus the frame's half sizes less the "
                 "platform's half size (volume mode: minus the frame's half sizes)")
      ->type_name("X,Y,Z")
      ->check(vec3_check());
  app.add_option("--hi", a->hi, "position grid upper corner (m); default the opposite of --lo's")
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
  app.add_option("--force", a->force,
                 "disturbance force half range per axis (N); default 10 % of the platform's "
                 "weight m |g|")
      ->type_name("N")
      ->check(number(Bound::NonNegative));
  app.add_option("--moment", a->moment,
                 "disturbance moment half range per axis (N m); default the default force at a "
                 "0.1 m lever arm")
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
  app.add_flag("--quiet", a->quiet, "no progress on stderr");
  app.add_flag("--interference-free", a->interference_free,
               "volume mode: a position with interference is not in the workspace");
  return [a] { return run_workspace(*a); };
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
