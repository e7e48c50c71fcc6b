// `cdpr workspace`: wrench-feasible workspace scan of a robot, written as CSV.
#include <unistd.h>

#include <array>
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
void write_atomically(const std::string& path, const ScanResult& scan) {
  std::ostringstream os;
  write_scan_csv(os, scan);
  write_file_atomic(path, os.str());
}

struct WorkspaceArgs {
  std::string robot, out, mode = "position";
  std::string lo = "-0.9,-1.9,-0.4", hi = "0.9,1.9,0.4", n = "19,39,9", rot = "0,0,0",
              pos = "0,0,0";
  double max_angle = 0.5, force = 10, moment = 1;
  int n_rot = 11;
};

int run_workspace(const WorkspaceArgs& a) {
  const Vec3 lo = *parse_vec3(a.lo), hi = *parse_vec3(a.hi);
  for (int k = 0; k < 3; ++k)
    if (lo[k] > hi[k])
      throw UsageError(std::string("--lo, --hi: expected lo <= hi on each axis, got ") + "xyz"[k] +
                       " from " + format_shortest(lo[k]) + " to " + format_shortest(hi[k]));
  const RobotModel robot = load_robot(a.robot);
  Vec6 half;
  half << a.force, a.force, a.force, a.moment, a.moment, a.moment;
  ScanResult scan;
  // The validators have checked every text, so the parses below succeed.
  if (a.mode == "position") {
    const Mat3 R = exp_so3(*parse_vec3(a.rot));
    scan = scan_positions(robot, lo, hi, *parse_counts(a.n), R, half);
  } else {
    scan = scan_orientations(robot, *parse_vec3(a.pos), a.max_angle, a.n_rot, half);
  }
  write_atomically(a.out, scan);
  std::printf("%s: %zu poses, feasible fraction %.4f", a.out.c_str(), scan.rows.size(),
              scan.feasible_fraction);
  if (a.mode == "position") std::printf(", feasible volume %.4f m^3", scan.feasible_volume_m3);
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
      ->check(one_of({"position", "orientation"}));
  app.add_option("--lo", a->lo, "position grid lower corner (m)")
      ->type_name("X,Y,Z")
      ->check(vec3_check());
  app.add_option("--hi", a->hi, "position grid upper corner (m)")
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
  return [a] { return run_workspace(*a); };
}

const CommandRegistrar reg(
    {"workspace", "scan the wrench-feasible workspace and write a CSV",
     "cdpr workspace ROBOT.json --out FILE.csv [--mode position|orientation] [options]",
     "A pose is feasible if every wrench gravity + d, |d| within the disturbance box\n"
     "(--force on each force axis, --moment on each moment axis), is produced with tensions\n"
     "in the robot's [t_min, t_max]; margin_N is the minimum tension slack over the box.\n"
     "Columns: x_m,y_m,z_m,rx_rad,ry_rad,rz_rad,full_rank,wrench_closure,feasible,margin_N.",
     configure});

}  // namespace
}  // namespace cdpr::cli
