// The hostile-input suite: one table of cases, each one hostile input to the `cdpr` CLI with the
// exit status it must end in and the words the first line of its error must hold (the file, the
// field or option, the bad value, the allowed range). The limits are docs/INPUT_LIMITS.md.
// Each tests/hostile/cases_*.cpp holds the cases of one area; hostile_main.cpp runs them all.
#pragma once

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "../cli_util.hpp"

namespace cdpr::hostile {

namespace fs = std::filesystem;
using cdpr::test::read_file;
using nlohmann::json;

/// Exit statuses of the CLI: an input (file or field) refused, and a command line refused.
inline constexpr int kInputError = 1;
inline constexpr int kUsageError = 2;

struct Case {
  std::string name;
  std::function<void(const fs::path&)> setup;  ///< writes the inputs into the case folder
  std::string args;                            ///< `cdpr` arguments (through the shell)
  std::vector<std::string> first_line;         ///< each must appear in stderr's first line
  int code = kInputError;                      ///< the exit status it must end in
};

std::vector<Case> json_cases();      // cases_json.cpp: syntax, depth, size, file kinds
std::vector<Case> robot_cases();     // cases_robot.cpp: robot fields, pulleys, winches, cables
std::vector<Case> scenario_cases();  // cases_scenario.cpp: simulator, control, estimator, models
std::vector<Case> study_cases();     // cases_study.cpp: study specs and damaged journals
std::vector<Case> csv_cases();       // cases_csv.cpp: trajectory CSVs and identification logs
std::vector<Case> option_cases();    // cases_options.cpp: command-line options of every command
std::vector<Case> analysis_cases();  // cases_analysis.cpp: stability and workspace options
std::vector<Case> setup_cases();     // cases_setup.cpp: setup, check and CASPR import

inline const std::string kRobotFile =
    std::string(CDPR_SOURCE_DIR) + "/studies/robots/kntu_cdrpm.json";

inline void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

inline json robot() { return json::parse(cdpr::test::read_file(kRobotFile)); }

/// The robot with one field (a JSON pointer) replaced.
inline std::string robot_with(const std::string& pointer, const json& value) {
  json r = robot();
  r[json::json_pointer(pointer)] = value;
  return r.dump(2);
}

/// A short scenario on robot.json; `patch` is merged into it (RFC 7386).
inline std::string scenario(const json& patch = json::object()) {
  json s = {{"robot", "robot.json"},
            {"simulator", {{"dt_s", 5e-5}, {"t_end_s", 0.01}, {"log_rate_hz", 0}}}};
  s.merge_patch(patch);
  return s.dump(2);
}

/// A one-run study of scenario() as its base; `patch` is merged into it.
inline std::string study(const json& patch = json::object()) {
  json s = {{"name", "hostile"},
            {"base",
             {{"robot", "robot.json"},
              {"simulator", {{"dt_s", 5e-5}, {"t_end_s", 0.01}, {"log_rate_hz", 0}}}}}};
  s.merge_patch(patch);
  return s.dump(2);
}

/// `levels` nested arrays as a JSON value text.
inline std::string nested(int levels) {
  return std::string(levels, '[') + std::string(levels, ']');
}

/// A trajectory CSV of 4 rows (file rows 2..5) near the origin; cell (row, column) replaced.
inline std::string traj_csv(int bad_row = -1, int bad_col = -1, const std::string& bad = "") {
  std::string s = "t,x,y,z,qw,qx,qy,qz\n";
  for (int r = 0; r < 4; ++r) {
    std::vector<std::string> cells = {
        std::to_string(0.5 * r), std::to_string(0.01 * r), "0", "0", "1", "0", "0", "0"};
    if (r == bad_row) cells[static_cast<std::size_t>(bad_col)] = bad;
    for (std::size_t c = 0; c < cells.size(); ++c) s += (c ? "," : "") + cells[c];
    s += "\n";
  }
  return s;
}

/// An identification log of 12 rows (file rows 2..13) with 8 tensions; cell replaced.
inline std::string id_log(int bad_row = -1, const std::string& bad_col = "",
                          const std::string& bad = "") {
  std::vector<std::string> cols = {"t_s", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"};
  for (int i = 1; i <= 8; ++i) cols.push_back("t" + std::to_string(i) + "_N");
  std::string s;
  for (std::size_t c = 0; c < cols.size(); ++c) s += (c ? "," : "") + cols[c];
  s += "\n";
  for (int r = 0; r < 12; ++r) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      std::string v = c == 0   ? std::to_string(0.01 * r)
                      : c == 1 ? std::to_string(0.001 * r * r)
                      : c == 4 ? "1"
                      : c < 8  ? "0"
                               : "50";
      if (r == bad_row && cols[c] == bad_col) v = bad;
      s += (c ? "," : "") + v;
    }
    s += "\n";
  }
  return s;
}

inline bool fifo(const fs::path& p) { return ::mkfifo(p.c_str(), 0644) == 0; }

inline void sparse(const fs::path& p, std::uintmax_t bytes) {
  write(p, "{}");
  fs::resize_file(p, bytes);  // a hole: no disk space used
}

/// Writes robot.json (the real robot) and the given files.
inline std::function<void(const fs::path&)> files(
    std::vector<std::pair<std::string, std::string>> fs_) {
  return [fs_](const fs::path& d) {
    fs::copy_file(kRobotFile, d / "robot.json", fs::copy_options::overwrite_existing);
    for (const auto& [name, text] : fs_) write(d / name, text);
  };
}

/// A scenario whose `simulator` object is `simulator` (merged into scenario()'s).
inline std::function<void(const fs::path&)> sim_with(const json& simulator) {
  return files({{"scen.json", scenario({{"simulator", simulator}})}});
}

/// The `cdpr simulate` command line the scenario cases run on scen.json.
inline const std::string kSim = "simulate scen.json --no-log --quiet --out o ";

/// robot.json, scen.json, a regular file "afile" and a folder "adir", plus `more`: the
/// obstacles of the --out cases.
inline std::function<void(const fs::path&)> with_obstacles(
    std::vector<std::pair<std::string, std::string>> more = {}) {
  more.emplace_back("scen.json", scenario());
  more.emplace_back("afile", "not a folder\n");
  return [more](const fs::path& d) {
    files(more)(d);
    fs::create_directories(d / "adir");
  };
}

/// The CASPR model tests/data/caspr/MACARM copied into the case folder as m/, its bodies and
/// cables text edited by `edit` (an empty text: that file left out), and a regular file "afile".
inline std::function<void(const fs::path&)> caspr_model(
    std::function<void(std::string& bodies, std::string& cables)> edit) {
  return [edit](const fs::path& d) {
    const fs::path src = fs::path(CDPR_SOURCE_DIR) / "tests/data/caspr/MACARM";
    std::string bodies = read_file(src / "MACARM_bodies.xml");
    std::string cables = read_file(src / "MACARM_cables.xml");
    edit(bodies, cables);
    fs::create_directories(d / "m");
    if (!bodies.empty()) write(d / "m/MACARM_bodies.xml", bodies);
    if (!cables.empty()) write(d / "m/MACARM_cables.xml", cables);
    write(d / "afile", "not a folder\n");
  };
}

}  // namespace cdpr::hostile
