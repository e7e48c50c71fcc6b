// `cdpr workspace`: wrench-feasible workspace scan of a robot, written as CSV.
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/sim_output.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cdpr/workspace/workspace.hpp"
#include "cli.hpp"

namespace cdpr::cli {
namespace {

Vec3 parse_vec3(const Args& args, const std::string& name) {
  const std::string s = args.get(name);
  std::istringstream is(s);
  Vec3 v;
  char sep = 0;
  if (!(is >> v.x() >> sep >> v.y() >> sep >> v.z()) || !is.eof())
    throw std::runtime_error("--" + name + ": expected x,y,z, got \"" + s + "\"");
  return v;
}

std::array<int, 3> parse_counts(const Args& args, const std::string& name) {
  const Vec3 v = parse_vec3(args, name);
  std::array<int, 3> n{};
  for (int k = 0; k < 3; ++k) {
    n[k] = static_cast<int>(v[k]);
    if (n[k] < 1 || static_cast<double>(n[k]) != v[k])
      throw std::runtime_error("--" + name + ": expected three positive integers");
  }
  return n;
}

// Through write_file_atomic (temp file in the same folder, then rename; creates the folder):
// a reader never sees a half-written file.
void write_atomically(const std::string& path, const ScanResult& scan) {
  std::ostringstream os;
  write_scan_csv(os, scan);
  write_file_atomic(path, os.str());
}

int run_workspace(const Args& args) {
  if (args.positional().size() != 1)
    throw std::runtime_error("cdpr workspace: expected one robot JSON file (see --help)");
  const RobotModel robot = load_robot(args.positional()[0]);
  const std::string out = args.get("out");
  if (out.empty()) throw std::runtime_error("cdpr workspace: --out FILE.csv is required");
  const double f = args.get_double("force"), mo = args.get_double("moment");
  Vec6 half;
  half << f, f, f, mo, mo, mo;
  const std::string mode = args.get("mode");
  ScanResult scan;
  if (mode == "position") {
    const Mat3 R = exp_so3(parse_vec3(args, "rot"));
    scan = scan_positions(robot, parse_vec3(args, "lo"), parse_vec3(args, "hi"),
                          parse_counts(args, "n"), R, half);
  } else if (mode == "orientation") {
    const long n = args.get_long("n-rot");
    if (n < 1) throw std::runtime_error("--n-rot: expected a positive integer");
    scan = scan_orientations(robot, parse_vec3(args, "pos"), args.get_double("max-angle"),
                             static_cast<int>(n), half);
  } else {
    throw std::runtime_error("--mode: expected position or orientation, got \"" + mode + "\"");
  }
  write_atomically(out, scan);
  std::printf("%s: %zu poses, feasible fraction %.4f", out.c_str(), scan.rows.size(),
              scan.feasible_fraction);
  if (mode == "position") std::printf(", feasible volume %.4f m^3", scan.feasible_volume_m3);
  std::printf("\n");
  return 0;
}

const CommandRegistrar reg(
    {"workspace",
     "scan the wrench-feasible workspace and write a CSV",
     "cdpr workspace ROBOT.json --out FILE.csv [--mode position|orientation] [options]",
     "A pose is feasible if every wrench gravity + d, |d| within the disturbance box\n"
     "(--force on each force axis, --moment on each moment axis), is produced with tensions\n"
     "in the robot's [t_min, t_max]; margin_N is the minimum tension slack over the box.\n"
     "Columns: x_m,y_m,z_m,rx_rad,ry_rad,rz_rad,full_rank,wrench_closure,feasible,margin_N.",
     {{"out", "FILE", "output CSV (written to a temporary file, then renamed)", ""},
      {"mode", "MODE", "position (grid over positions) or orientation (over rotation vectors)",
       "position"},
      {"lo", "X,Y,Z", "position grid lower corner (m)", "-0.9,-1.9,-0.4"},
      {"hi", "X,Y,Z", "position grid upper corner (m)", "0.9,1.9,0.4"},
      {"n", "NX,NY,NZ", "position grid points per axis", "19,39,9"},
      {"rot", "RX,RY,RZ", "fixed rotation vector for position scans (rad)", "0,0,0"},
      {"pos", "X,Y,Z", "fixed position for orientation scans (m)", "0,0,0"},
      {"max-angle", "RAD", "orientation grid half range per rotation-vector axis", "0.5"},
      {"n-rot", "N", "orientation grid points per axis", "11"},
      {"force", "N", "disturbance force half range per axis", "10"},
      {"moment", "NM", "disturbance moment half range per axis", "1"}},
     run_workspace});

}  // namespace
}  // namespace cdpr::cli
