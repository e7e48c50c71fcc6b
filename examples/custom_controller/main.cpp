// An external program on top of the installed library: registers its own controller ("pid",
// pid_controller.cpp), checks that it keeps the cdpr::Controller contract, runs a study that
// compares it with the built-in workspace PD, and checks the outcome against the analytic answer.
// It includes only the installed public headers (<cdpr/...>) and links cdpr::core and
// cdpr::studies from find_package(cdpr) (README.md).
//
//   cdpr_custom_controller <study.json> <out_dir>
//
// Checks (exit status 1 if one fails):
//  - contract: a bad option is refused by the entry's check_options through
//    ControllerConfig::validate; internal_state() is the integral; after reset() a run repeats
//    the first one exactly (the integral and advance_clock()'s clock both restart);
//  - every run of the spec finished, status "ok" (the journal, out_dir/journal.jsonl);
//  - workspace PD: the final error is the steady state of K_pw e = -d, |e| = |d| / K_pw per axis
//    (the disturbance d and K_pw are read from the spec), within 2 %;
//  - PID: the final position and rotation errors are below a tenth of the PD's (the integral
//    removes the steady-state error of a constant disturbance);
//  - PID with integral_limit 0: the integral term is exactly zero, so the run equals the PD's.
#include <cdpr/control/controller.hpp>
#include <cdpr/model/robot_model.hpp>
#include <cdpr/studies/study.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "pid_controller.hpp"

namespace {

int failures = 0;
void check(bool ok, const std::string& what) {
  std::printf("%s  %s\n", ok ? "ok  " : "FAIL", what.c_str());
  if (!ok) ++failures;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

struct FinalError {
  double position_m = NAN, rotation_deg = NAN;
};

// The last row of a run's log (out_dir/logs/run_<id>.csv), by column name.
FinalError final_error(const std::string& path) {
  std::ifstream in(path);
  std::string header, line, last;
  if (!std::getline(in, header)) return {};
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  const std::vector<std::string> names = split(header), values = split(last);
  std::map<std::string, double> row;
  for (std::size_t k = 0; k < names.size() && k < values.size(); ++k)
    row[names[k]] = std::stod(values[k]);
  FinalError e;
  e.position_m = std::hypot(row["ex_m"], row["ey_m"], row["ez_m"]);
  e.rotation_deg = std::hypot(row["erx_deg"], row["ery_deg"], row["erz_deg"]);
  return e;
}

double norm3(const nlohmann::json& v, int first) {
  return std::hypot(v[first].get<double>(), v[first + 1].get<double>(), v[first + 2].get<double>());
}

// Two control calls 10 ms apart with the platform 1 cm off the reference: the integral's state.
cdpr::Vec6 two_calls(cdpr::Controller& c) {
  cdpr::Reference ref;
  ref.pose.p_world = cdpr::Vec3(0.0, 0.0, -0.1);
  cdpr::Measurement y;
  y.pose.p_world = cdpr::Vec3(0.01, 0.0, -0.1);
  for (const double t : {0.0, 0.01}) {
    ref.t_s = t;
    c.compute(y, ref);
  }
  return c.internal_state().head<6>();
}

// The controller contract, on the controller itself rather than through a study.
void check_contract() {
  cdpr::ControllerConfig bad;
  bad.type = "pid";
  bad.options.set("Kiw", cdpr::OptionValue::of_vec6(cdpr::Vec6::Constant(-1.0)));
  std::string why;
  const bool refused = !bad.validate(&why);
  check(refused && why.rfind("Kiw:", 0) == 0,
        "a negative Kiw is refused by the entry's check_options (\"" + why + "\")");

  const cdpr::RobotModel robot(cdpr::default_robot_params());
  cdpr::ControllerConfig config;
  config.type = "pid";
  const std::unique_ptr<cdpr::Controller> pid = cdpr::make_controller(robot, config);
  const cdpr::Vec6 first = two_calls(*pid);
  // I = e(0) 0.01 s: only x is off, by -1 cm (e = x_d - x).
  check(pid->internal_state().size() == 6 && std::abs(first[0] + 1e-4) < 1e-12 &&
            first.tail<5>().isZero(),
        "internal_state() is the integral of the error");
  pid->reset();
  check(pid->internal_state().isZero(), "reset() clears the integral");
  check(two_calls(*pid) == first, "after reset() a run repeats the first (the clock restarts)");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <study.json> <out_dir>\n", argv[0]);
    return 2;
  }
  try {
    // Register before anything reads the registry: load_spec validates every run's scenario.
    example::register_pid_controller();
    check_contract();

    const cdpr::study::Spec spec = cdpr::study::load_spec(argv[1]);
    cdpr::study::RunnerOptions opt;
    opt.out_dir = argv[2];
    opt.fresh = true;
    opt.progress = false;
    const int rc = cdpr::study::run_study(spec, opt);
    check(rc == 0, "run_study returned " + std::to_string(rc));

    std::map<std::size_t, std::string> status;
    std::ifstream journal(opt.out_dir + "/journal.jsonl");
    for (std::string line; std::getline(journal, line);) {
      const nlohmann::json j = nlohmann::json::parse(line);
      if (j.contains("run_id")) status[j["run_id"].get<std::size_t>()] = j.value("status", "");
    }
    check(status.size() == spec.runs.size(), std::to_string(status.size()) + " of " +
                                                 std::to_string(spec.runs.size()) +
                                                 " runs in the journal");
    for (const cdpr::study::Run& r : spec.runs)
      check(status.count(r.id) && status[r.id] == "ok",
            "run " + std::to_string(r.id) + " status \"" + status[r.id] + "\"");

    // The analytic steady state of the PD: K_pw e = -d per axis (docs/MODEL.md §Controllers).
    const nlohmann::json& base = spec.raw.at("base");
    const nlohmann::json& d = base.at("plant").at("disturbance").at("amplitude");
    const double Kpw = base.at("controller").at("Kpw").get<double>();
    const double pd_position_m = norm3(d, 0) / Kpw;
    const double pd_rotation_deg = norm3(d, 3) / Kpw * 180.0 / M_PI;

    FinalError pd, pid, pid_clipped;
    for (const cdpr::study::Run& r : spec.runs) {
      const nlohmann::json& c = r.scenario.at("controller");
      const FinalError e = final_error(opt.out_dir + "/logs/run_" + std::to_string(r.id) + ".csv");
      std::printf("run %zu  %-9s  final error %.4g m  %.4g deg\n", r.id,
                  c.at("type").get<std::string>().c_str(), e.position_m, e.rotation_deg);
      if (c.at("type") == "workspace")
        pd = e;
      else if (c.value("integral_limit", 1.0) == 0.0)
        pid_clipped = e;
      else
        pid = e;
    }
    std::printf("analytic PD steady state: %.4g m  %.4g deg\n", pd_position_m, pd_rotation_deg);
    check(std::abs(pd.position_m - pd_position_m) <= 0.02 * pd_position_m &&
              std::abs(pd.rotation_deg - pd_rotation_deg) <= 0.02 * pd_rotation_deg,
          "workspace PD settles at |d| / K_pw (2 %)");
    check(pid.position_m < 0.1 * pd.position_m && pid.rotation_deg < 0.1 * pd.rotation_deg,
          "PID final error below a tenth of the PD's");
    check(pid_clipped.position_m == pd.position_m && pid_clipped.rotation_deg == pd.rotation_deg,
          "PID with integral_limit 0 equals the PD");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdpr_custom_controller: %s\n", e.what());
    return 1;
  }
  std::printf("%s\n", failures ? "FAILED" : "all checks passed");
  return failures ? 1 : 0;
}
