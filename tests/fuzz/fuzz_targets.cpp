// The fuzz targets of fuzz_targets.hpp.
#include "fuzz_targets.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <typeinfo>

#include "cdpr/ident/identification.hpp"
#include "cdpr/io/ident_csv.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/studies/study.hpp"
#include "cdpr/trajectory/trajectory.hpp"

#ifndef CDPR_SOURCE_DIR
#error "CDPR_SOURCE_DIR must name the repository (the fixtures are copied from it)"
#endif

namespace cdpr::fuzz {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void finding(const std::string& target, const std::string& what) {
  std::fprintf(stderr, "cdpr fuzz %s: FINDING: %s\n", target.c_str(), what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// Runs `body`; a ConfigError is a clean rejection, anything else a finding.
template <class F>
void expect_clean(const char* target, F&& body) {
  try {
    body();
  } catch (const ConfigError&) {
  } catch (const std::exception& e) {
    finding(target, std::string("unexpected exception ") + typeid(e).name() + ": " + e.what());
  } catch (...) {
    finding(target, "unexpected non-std exception");
  }
}

std::string write_input(const std::string& rel, const std::uint8_t* data, std::size_t size) {
  const std::string path = work_dir() + "/" + rel;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) finding("setup", "cannot write " + path);
  return path;
}

/// An accepted trajectory must evaluate to finite references everywhere.
void check_trajectory(const char* target, const Trajectory& traj) {
  const double T = traj.duration_s();
  if (!std::isfinite(T) || T < 0)
    finding(target, "accepted trajectory with duration " + std::to_string(T));
  for (double t : {-1.0, 0.0, 0.25 * T, 0.5 * T, T, T + 1.0}) {
    Reference r;
    traj.evaluate(t, r);
    if (!r.pose.p_world.allFinite() || !r.pose.R_world_platform.allFinite() ||
        !r.twist.allFinite() || !r.accel.allFinite())
      finding(target,
              "accepted trajectory gives a non-finite reference at t = " + std::to_string(t));
  }
}

// A small valid sampled path (a hold with a slow turn about z) that scenario inputs may name.
constexpr const char* kTrajectoryCsv =
    "t,x,y,z,qw,qx,qy,qz\n"
    "0,0,0,-0.1,1,0,0,0\n"
    "0.5,0.01,0,-0.1,0.9999,0,0,0.01414\n"
    "1,0.02,0.01,-0.1,0.9998,0,0,0.02\n"
    "1.5,0.02,0.02,-0.09,0.9998,0,0,0.02\n";

/// Upper bound of the run count of a spec's grid, or -1 if the document is not a spec with a
/// readable grid (the loader then rejects it itself).
double grid_size(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("axes") || !j["axes"].is_array()) return 1;
  double total = 1;
  for (const auto& a : j["axes"]) {
    const nlohmann::json* m = &a;
    if (a.is_object() && a.contains("zip") && a["zip"].is_array() && !a["zip"].empty())
      m = &a["zip"][0];
    if (!m->is_object()) continue;
    double n = 1;
    if (m->contains("values") && (*m)["values"].is_array()) n = double((*m)["values"].size());
    for (const char* k : {"linspace", "logspace"})
      if (m->contains(k) && (*m)[k].is_array() && (*m)[k].size() == 3 && (*m)[k][2].is_number())
        n = std::max(n, std::abs((*m)[k][2].get<double>()));
    if (m->contains("workspace_samples") && (*m)["workspace_samples"].is_object() &&
        (*m)["workspace_samples"].contains("count") &&
        (*m)["workspace_samples"]["count"].is_number())
      n = std::max(n, std::abs((*m)["workspace_samples"]["count"].get<double>()));
    total *= std::max(n, 1.0);
  }
  return total;
}

}  // namespace

const std::string& work_dir() {
  // Never destroyed: the exit handler below runs after the static destructors.
  static const std::string& dir = *new std::string([] {
    std::string tmpl = (fs::temp_directory_path() / "cdpr-fuzz-XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) finding("setup", "mkdtemp failed");
    const fs::path d(tmpl), src(CDPR_SOURCE_DIR);
    fs::create_directories(d / "robots");
    fs::create_directories(d / "scenarios");
    fs::copy_file(src / "studies/robots/kntu_cdrpm.json", d / "robots/kntu_cdrpm.json");
    fs::copy_file(src / "studies/scenarios/paper_helix.json", d / "scenarios/paper_helix.json");
    fs::copy_file(src / "results/identification/estimates.json", d / "estimates.json");
    std::ofstream(d / "trajectory.csv") << kTrajectoryCsv;
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(work_dir(), ec);
    });
    return tmpl;
  }());
  return dir;
}

int robot(const std::uint8_t* data, std::size_t size) {
  const std::string path = write_input("robot_input.json", data, size);
  expect_clean("robot", [&] {
    const RobotModel model = load_robot(path);
    // An accepted robot writes back to a document that reads back with the same cables.
    RobotModel again = [&] {
      try {
        return robot_from_json(robot_to_json(model), "round trip");
      } catch (const std::exception& e) {
        finding("robot", std::string("accepted robot does not read back: ") + e.what());
      }
    }();
    if (again.num_cables() != model.num_cables()) finding("robot", "round trip changed the cables");
  });
  return 0;
}

int scenario(const std::uint8_t* data, std::size_t size) {
  // In scenarios/, so "../robots/kntu_cdrpm.json", "../trajectory.csv" and "../estimates.json"
  // resolve (studies/scenarios/paper_helix.json names its robot that way).
  const std::string path = write_input("scenarios/input.json", data, size);
  expect_clean("scenario", [&] {
    const Scenario sc = load_scenario(path);
    if (!sc.plant_robot || !sc.controller_robot || !sc.trajectory)
      finding("scenario", "accepted scenario without robot, model or trajectory");
    check_trajectory("scenario", *sc.trajectory);
  });
  return 0;
}

int study_spec(const std::uint8_t* data, std::size_t size) {
  // The loader allows up to 10^6 values an axis and checks every run (~1 ms each) by design, so
  // large grids are declined here: the time limit is for hangs, not for legitimately big sweeps.
  try {
    const auto j = nlohmann::json::parse(data, data + size, nullptr, false, true);
    if (!j.is_discarded() && grid_size(j) > 64) return -1;
  } catch (const std::exception&) {
  }
  const std::string path = write_input("input.json", data, size);
  expect_clean("study_spec", [&] {
    const study::Spec spec = study::load_spec(path, true);
    if (spec.runs.empty()) finding("study_spec", "accepted spec with no runs");
  });
  return 0;
}

int trajectory_csv(const std::uint8_t* data, std::size_t size) {
  const std::string path = write_input("input.csv", data, size);
  expect_clean("trajectory_csv",
               [&] { check_trajectory("trajectory_csv", *load_csv_trajectory(path)); });
  expect_clean("trajectory_csv",
               [&] { check_trajectory("trajectory_csv", *load_csv_trajectory(path, 1e-6)); });
  return 0;
}

int ident_log(const std::uint8_t* data, std::size_t size) {
  const std::string path = write_input("input_log.csv", data, size);
  // As `cdpr identify` reads it for a dynamic fit (8 cables, tension limit 500 N) and for a
  // calibration.
  // (Every sample may be excluded as slack or saturated; the fit, not the reader, refuses that.)
  const VecM t_max = VecM::Constant(8, 500.0);
  expect_clean("ident_log",
               [&] { (void)read_identification_log(path, 8, true, false, 2, &t_max); });
  expect_clean("ident_log", [&] { (void)read_identification_log(path, 8, false, true, 1); });
  return 0;
}

const std::vector<TargetInfo>& targets() {
  static const std::vector<TargetInfo> all = {{"robot", robot},
                                              {"scenario", scenario},
                                              {"study_spec", study_spec},
                                              {"trajectory_csv", trajectory_csv},
                                              {"ident_log", ident_log}};
  return all;
}

}  // namespace cdpr::fuzz
