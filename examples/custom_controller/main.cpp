// An external program on top of the installed library: registers its own controller ("pid",
// pid_controller.cpp), runs a study that compares it with the built-in workspace PD, and checks
// the outcome against the analytic answer.
//
//   cdpr_custom_controller <study.json> <out_dir>
//
// Checks (exit status 1 if one fails):
//  - every run of the spec finished, status "ok" (the journal, out_dir/journal.jsonl);
//  - workspace PD: the final error is the steady state of K_pw e = -d, |e| = |d| / K_pw per axis
//    (the disturbance d and K_pw are read from the spec), within 2 %;
//  - PID: the final position and rotation errors are below a tenth of the PD's (the integral
//    removes the steady-state error of a constant disturbance);
//  - PID with integral_limit 0: the integral term is exactly zero, so the run equals the PD's.
#include <cdpr/control/controller.hpp>
#include <cdpr/studies/study.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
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

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <study.json> <out_dir>\n", argv[0]);
    return 2;
  }
  try {
    // Register before anything reads the registry: load_spec validates every run's scenario.
    example::register_pid_controller();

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
