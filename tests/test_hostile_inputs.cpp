// Hostile inputs to the `cdpr` CLI: every case must end in a clear error (non-zero exit status,
// not a signal, within seconds) whose message names the file, the field and the bad value.
// One table of cases over robot, scenario, study spec, trajectory CSV, identification log,
// journal and command-line options; the limits are those of README.md §Input limits.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_util.hpp"

namespace {

namespace fs = std::filesystem;
using cdpr::test::read_file;
using nlohmann::json;

const std::string kRobotFile = std::string(CDPR_SOURCE_DIR) + "/studies/robots/kntu_cdrpm.json";

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

json robot() { return json::parse(read_file(kRobotFile)); }

// The robot with one field (a JSON pointer) replaced.
std::string robot_with(const std::string& pointer, const json& value) {
  json r = robot();
  r[json::json_pointer(pointer)] = value;
  return r.dump(2);
}

// A short scenario on robot.json; `patch` is merged into it (RFC 7386).
std::string scenario(const json& patch = json::object()) {
  json s = {{"robot", "robot.json"},
            {"simulator", {{"dt_s", 5e-5}, {"t_end_s", 0.01}, {"log_rate_hz", 0}}}};
  s.merge_patch(patch);
  return s.dump(2);
}

std::string study(const json& patch = json::object()) {
  json s = {{"name", "hostile"},
            {"base",
             {{"robot", "robot.json"},
              {"simulator", {{"dt_s", 5e-5}, {"t_end_s", 0.01}, {"log_rate_hz", 0}}}}}};
  s.merge_patch(patch);
  return s.dump(2);
}

// `levels` nested arrays as a JSON value text.
std::string nested(int levels) { return std::string(levels, '[') + std::string(levels, ']'); }

// A trajectory CSV of 4 rows (file rows 2..5) near the origin; cell (row, column) replaced.
std::string traj_csv(int bad_row = -1, int bad_col = -1, const std::string& bad = "") {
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

// An identification log of 12 rows (file rows 2..13) with 8 tensions; cell replaced.
std::string id_log(int bad_row = -1, const std::string& bad_col = "", const std::string& bad = "") {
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

void fifo(const fs::path& p) { ASSERT_EQ(::mkfifo(p.c_str(), 0644), 0); }

void sparse(const fs::path& p, std::uintmax_t bytes) {
  write(p, "{}");
  fs::resize_file(p, bytes);  // a hole: no disk space used
}

struct Case {
  std::string name;
  std::function<void(const fs::path&)> setup;  ///< writes the inputs into the case folder
  std::string args;                            ///< `cdpr` arguments (through the shell)
  std::vector<std::string> expect;             ///< each must appear in stderr
};

// Writes robot.json (the real robot) and the given files.
std::function<void(const fs::path&)> files(std::vector<std::pair<std::string, std::string>> fs_) {
  return [fs_](const fs::path& d) {
    fs::copy_file(kRobotFile, d / "robot.json", fs::copy_options::overwrite_existing);
    for (const auto& [name, text] : fs_) write(d / name, text);
  };
}

// Runs a one-run study so that out/journal.jsonl exists, then replaces its line `line` (1-based;
// 0 appends) by `text`.
std::function<void(const fs::path&)> journal(int line, const std::string& text) {
  return [line, text](const fs::path& d) {
    files({{"spec.json", study()}})(d);
    const cdpr::test::CliResult r = cdpr::test::run_cdpr("study spec.json --out out --quiet", d);
    ASSERT_EQ(r.code, 0) << r.err;
    std::string j = read_file(d / "out/journal.jsonl"), out;
    std::size_t pos = 0;
    for (int k = 1; pos < j.size(); ++k) {
      const std::size_t nl = j.find('\n', pos);
      out += (k == line ? text : j.substr(pos, nl - pos)) + "\n";
      pos = nl + 1;
    }
    if (line == 0) out += text + "\n";
    write(d / "out/journal.jsonl", out);
  };
}

std::vector<Case> cases() {
  const std::string sim = "simulate scen.json --no-log --quiet --out o ";
  const std::string ident = "identify log.csv --robot robot.json --out est.json ";
  const std::string ws = "workspace robot.json --out ws.csv ";
  const json traj = {{"trajectory", {{"type", "csv"}, {"path", "traj.csv"}}}};
  auto sim_with = [&](const json& simulator) {
    return files({{"scen.json", scenario({{"simulator", simulator}})}});
  };
  auto csv_case = [&](const std::string& csv) {
    return files({{"scen.json", scenario(traj)}, {"traj.csv", csv}});
  };
  return {
      // --- JSON depth, size, syntax, file kind (any JSON input) ---------------------------
      {"DeepRobotName", files({{"r.json", [] {
                                  std::string t = robot_with("/name", "DEEP");
                                  return t.replace(t.find("\"DEEP\""), 6, nested(60000));
                                }()}}),
       "robot r.json", {"r.json", "line", "deeper than 64"}},
      {"DeepScenario", files({{"scen.json", "{\"description\": " + nested(60000) + "}"}}), sim,
       {"scen.json", "line 1", "deeper than 64"}},
      {"DeepSpecNotesList",
       files({{"spec.json", "{\"name\": \"x\", \"base\": {},\n\"report_notes\": " + nested(60000) +
                                "}"}}),
       "study spec.json --list", {"spec.json", "line 2", "deeper than 64"}},
      {"DeepSpecObjects",
       files({{"spec.json", "{\"base\": " + [] {
                 std::string s;
                 for (int i = 0; i < 1000; ++i) s += "{\"a\": ";
                 return s + "1" + std::string(1000, '}');
               }() + "}"}}),
       "study spec.json", {"spec.json", "deeper than 64"}},
      {"DeepEstimates",
       files({{"scen.json",
               scenario({{"controller", {{"model", {{"identified", "est.json"}}}}}})},
              {"est.json", "{\"model\": " + nested(100) + "}"}}),
       sim, {"est.json", "deeper than 64"}},
      {"HugeJson", [](const fs::path& d) { sparse(d / "big.json", 300ull << 20); },
       "robot big.json", {"big.json", "314572800 bytes", "268435456"}},
      {"TruncatedRobot", files({{"r.json", read_file(kRobotFile).substr(0, 300)}}),
       "robot r.json", {"r.json", "invalid JSON", "line"}},
      {"ScenarioSyntax", files({{"scen.json", "{\n\"robot\": \"robot.json\",\n\"x\": ]\n}"}}), sim,
       {"scen.json", "line 3", "invalid JSON"}},
      {"NumberOverflow", files({{"scen.json", scenario().replace(0, 1, "{\"seed\": 1e999,")}}),
       sim, {"scen.json", "1e999"}},
      {"RobotFifo", [](const fs::path& d) { fifo(d / "r.json"); }, "robot r.json",
       {"r.json", "not a regular file"}},
      {"SpecFifo", [](const fs::path& d) { fifo(d / "s.json"); }, "study s.json --list",
       {"s.json", "not a regular file"}},
      // --- robot fields --------------------------------------------------------------------
      {"RobotAnchorSize", files({{"r.json", robot_with("/cables/3/frame_anchor_m", {1, 2})}}),
       "robot r.json", {"r.json", "cables[3].frame_anchor_m", "got 2"}},
      {"RobotHalfLengthZero", files({{"r.json", robot_with("/frame/half_length_m", 0)}}),
       "robot r.json", {"r.json", "frame.half_length_m", "got 0"}},
      {"RobotUnknownField", files({{"r.json", robot_with("/platform/masss_kg", 5)}}),
       "robot r.json", {"r.json", "platform.masss_kg", "unknown field"}},
      {"RobotAnchorString", files({{"r.json", robot_with("/cables/0/platform_anchor_m/1", "x")}}),
       "robot r.json", {"r.json", "cables[0].platform_anchor_m[1]", "a string"}},
      {"RobotMassNegative", files({{"r.json", robot_with("/platform/mass_kg", -1)}}),
       "robot r.json", {"r.json", "mass_kg", "-1"}},
      {"RobotTensionOrder", files({{"r.json", robot_with("/tension_N/min", 600)}}),
       "robot r.json", {"r.json", "tension_N", "600"}},
      {"RobotHugeMass", files({{"r.json", robot_with("/platform/mass_kg", 1e308)}}),
       "robot r.json", {"r.json", "mass_kg", "1e+308"}},
      // --- scenario fields -------------------------------------------------------------------
      {"DtTiny", sim_with({{"dt_s", 1e-300}}), sim, {"scen.json", "dt_s", "1e-300"}},
      {"TEndHuge", sim_with({{"t_end_s", 1e300}}), sim, {"scen.json", "t_end_s", "1e+300"}},
      {"TEndNegative", sim_with({{"t_end_s", -5}}), sim, {"scen.json", "t_end_s", "-5"}},
      {"TEndZero", sim_with({{"t_end_s", 0}}), sim, {"scen.json", "t_end_s", "got 0"}},
      {"TooManySteps", sim_with({{"t_end_s", 1e5}}), sim,
       {"t_end_s", "1e+05", "2e+09 steps", "--force"}},
      {"TooManyStepsForced", sim_with({{"t_end_s", 1e8}}), sim + "--force",
       {"t_end_s", "1e+08", "2e+12 steps", "1e+12"}},
      {"RateHuge", sim_with({{"control", {{"rate_hz", 1e300}}}}), sim,
       {"scen.json", "rate_hz", "1e+300"}},
      {"RateTiny", sim_with({{"control", {{"rate_hz", 1e-300}}}}), sim,
       {"rate_hz", "1e-300"}},
      {"LogRateTiny", sim_with({{"log_rate_hz", 1e-300}}), sim,
       {"scen.json", "log_rate_hz", "1e-300"}},
      {"LogRateNegative", sim_with({{"log_rate_hz", -1}}), sim,
       {"scen.json", "log_rate_hz", "-1"}},
      {"NoiseNegative", sim_with({{"control", {{"mode", "sampled"}, {"noise_length_m", -0.1}}}}),
       sim, {"scen.json", "noise_length_m", "-0.1"}},
      {"DivergenceNegative", sim_with({{"divergence", {{"position_m", -1}}}}), sim,
       {"scen.json", "divergence.position_m", "-1"}},
      {"DelayHuge", sim_with({{"control", {{"mode", "sampled"}, {"delay_samples", 1e20}}}}), sim,
       {"scen.json", "delay_samples", "integer"}},
      {"EstimatorUnknown", sim_with({{"control", {{"estimator", "kalman"}}}}), sim,
       {"scen.json", "control.estimator", "\"forward_kinematics\"", "kalman"}},
      {"VelocityBandwidthZero",
       sim_with({{"control", {{"estimator", "forward_kinematics"}, {"velocity_bandwidth_hz", 0}}}}),
       sim, {"scen.json", "velocity_bandwidth_hz", "> 0 Hz", "got 0"}},
      {"VelocityBandwidthAboveNyquist",
       sim_with({{"control",
                  {{"rate_hz", 1000},
                   {"estimator", "forward_kinematics"},
                   {"velocity_bandwidth_hz", 501}}}}),
       sim, {"scen.json", "velocity_bandwidth_hz", "Nyquist", "500 Hz", "got 501 Hz"}},
      {"VelocityDampingNegative",
       sim_with({{"control", {{"estimator", "forward_kinematics"}, {"velocity_damping", -1}}}}),
       sim, {"scen.json", "velocity_damping", "got -1"}},
      {"EstimatorWithPoseNoise",
       sim_with({{"control",
                  {{"mode", "sampled"},
                   {"estimator", "forward_kinematics"},
                   {"noise_position_m", 1e-6}}}}),
       sim, {"scen.json", "noise_position_m", "\"true_pose\" only"}},
      {"DelayUnsignedWrap",
       files({{"scen.json",
               "{\"robot\": \"robot.json\", \"simulator\": {\"control\": {\"mode\": \"sampled\", "
               "\"delay_samples\": 18446744073709551615}}}"}}),
       sim, {"scen.json", "delay_samples", "18446744073709551615"}},
      {"ControllerUnknown", files({{"scen.json", scenario({{"controller", {{"type", "nope"}}}})}}),
       sim, {"scen.json", "controller.type", "nope"}},
      {"RobotMissing", files({{"scen.json", scenario({{"robot", "absent.json"}})}}), sim,
       {"absent.json"}},
      {"FailedEstimates",
       files({{"scen.json",
               scenario({{"controller", {{"model", {{"identified", "est.json"}}}}}})},
              {"est.json",
               R"({"dynamics": {"success": false, "failure_reason": "rank 3/10",
                   "model": {"mass_kg": 5}}})"}}),
       sim, {"est.json", "dynamics.success", "unsuccessful"}},
      {"EstimatesMassNegative",
       files({{"scen.json",
               scenario({{"controller", {{"model", {{"identified", "est.json"}}}}}})},
              {"est.json", R"({"model": {"mass_kg": -2}})"}}),
       sim, {"est.json", "model.mass_kg", "-2"}},
      // --- study spec ------------------------------------------------------------------------
      {"SpecNameDotDot", files({{"spec.json", study({{"name", ".."}})}}), "study spec.json",
       {"spec.json", "name", "\"..\""}},
      {"SpecNameSlash", files({{"spec.json", study({{"name", "a/b"}})}}), "study spec.json",
       {"spec.json", "name", "\"a/b\""}},
      {"SpecNameSpace", files({{"spec.json", study({{"name", "a b"}})}}), "study spec.json --list",
       {"spec.json", "name", "\"a b\""}},
      {"SpecNameHidden", files({{"spec.json", study({{"name", ".hidden"}})}}),
       "study spec.json --list", {"spec.json", "name", "\".hidden\""}},
      {"SpecNameLong", files({{"spec.json", study({{"name", std::string(101, 'n')}})}}),
       "study spec.json --list", {"spec.json", "name", std::string(101, 'n')}},
      {"SpecAxesOverflow",
       files({{"spec.json",
               study({{"axes", json::array({{{"path", "a"}, {"linspace", {0, 1, 100000}}},
                                            {{"path", "b"}, {"linspace", {0, 1, 100000}}},
                                            {{"path", "c"}, {"linspace", {0, 1, 100000}}},
                                            {{"path", "d"}, {"linspace", {0, 1, 100000}}}})}})}}),
       "study spec.json --list", {"spec.json", "axes", "more than 10000000 runs", "--force"}},
      {"SpecTooManyRuns",
       files({{"spec.json",
               study({{"axes", json::array({{{"path", "a"}, {"linspace", {0, 1, 4000}}},
                                            {{"path", "b"}, {"linspace", {0, 1, 4000}}}})}})}}),
       "study spec.json --list", {"spec.json", "axes", "10000000", "has 4000 values"}},
      {"SpecLinspaceCount",
       files({{"spec.json",
               study({{"axes", json::array({{{"path", "a"}, {"linspace", {0, 1, 1e7}}}})}})}}),
       "study spec.json --list", {"spec.json", "axes[0].linspace", "count"}},
      {"SpecLogMaxRunsNegative", files({{"spec.json", study({{"logs", {{"max_runs", -1}}}})}}),
       "study spec.json --list", {"spec.json", "logs.max_runs", "-1"}},
      {"SpecUnknownKey", files({{"spec.json", study({{"axis", json::array()}})}}),
       "study spec.json --list", {"spec.json", "axis", "unknown field"}},
      {"SpecAxisBadValue",
       files({{"spec.json",
               study({{"axes", json::array({{{"path", "simulator.t_end_s"},
                                             {"values", {0.01, -5}}}})}})}}),
       "study spec.json --list", {"spec.json", "t_end_s", "-5", "run 1"}},
      // --- trajectory CSV ------------------------------------------------------------------
      {"CsvDevZero", files({{"scen.json", scenario({{"trajectory", {{"type", "csv"},
                                                                    {"path", "/dev/zero"}}}})}}),
       sim, {"/dev/zero", "trajectory.path", "not a regular file"}},
      {"CsvFifo",
       [](const fs::path& d) {
         files({{"scen.json", scenario({{"trajectory", {{"type", "csv"}, {"path", "t.csv"}}}})}})(
             d);
         fifo(d / "t.csv");
       },
       sim, {"t.csv", "not a regular file"}},
      {"CsvHuge",
       [](const fs::path& d) {
         files({{"scen.json", scenario({{"trajectory", {{"type", "csv"}, {"path", "t.csv"}}}})}})(
             d);
         sparse(d / "t.csv", 9ull << 30);
       },
       sim, {"t.csv", "9663676416 bytes"}},
      {"CsvPlusMinus", csv_case(traj_csv(1, 1, "+-0.05")), sim,
       {"traj.csv", "row 3", "x", "\"+-0.05\""}},
      {"CsvHex", csv_case(traj_csv(2, 2, "0x10")), sim, {"traj.csv", "row 4", "y", "\"0x10\""}},
      {"CsvInf", csv_case(traj_csv(0, 3, "inf")), sim, {"traj.csv", "row 2", "z", "got inf"}},
      {"CsvNan", csv_case(traj_csv(3, 0, "nan")), sim, {"traj.csv", "row 5", "t", "got nan"}},
      {"CsvOutOfRange", csv_case(traj_csv(1, 1, "1e999")), sim,
       {"traj.csv", "row 3", "x", "\"1e999\""}},
      {"CsvInnerBlank", csv_case(traj_csv(1, 1, "1 2")), sim, {"traj.csv", "row 3", "\"1 2\""}},
      {"CsvHugeFinite", csv_case(traj_csv(2, 1, "1e308")), sim,
       {"traj.csv", "rows", "x", "not finite"}},
      // No t_end_s: the run ends with the trajectory, at t = 1e300 s.
      {"CsvEndsAt1e300",
       files({{"scen.json", scenario({{"trajectory", traj["trajectory"]},
                                      {"simulator", {{"t_end_s", nullptr}}}})},
              {"traj.csv", traj_csv(3, 0, "1e300")}}),
       sim, {"traj.csv", "1e+300"}},
      {"CsvTimesBackwards", csv_case(traj_csv(2, 0, "0.1")), sim,
       {"traj.csv", "row 4", "t", "0.1"}},
      {"CsvQuaternion", csv_case(traj_csv(1, 4, "0.5")), sim,
       {"traj.csv", "row 3", "qw", "norm 0.5"}},
      {"CsvMissingColumn", csv_case("t,x,y,z,qw,qx,qy\n0,0,0,0,1,0,0\n1,0,0,0,1,0,0\n"), sim,
       {"traj.csv", "missing columns", "qz"}},
      {"CsvShortRow", csv_case(traj_csv() + "3,0,0\n"), sim,
       {"traj.csv", "row 6", "expected 8 values, got 3"}},
      {"CsvSmoothingNegative",
       files({{"scen.json",
               scenario({{"trajectory",
                          {{"type", "csv"}, {"path", "traj.csv"}, {"smoothing_s3", -1}}}})},
              {"traj.csv", traj_csv()}}),
       sim, {"scen.json", "smoothing_s3", "-1"}},
      // --- identification log ----------------------------------------------------------------
      {"LogDevZero", files({}), "identify /dev/zero --robot robot.json --out est.json",
       {"/dev/zero", "not a regular file"}},
      {"LogFifo",
       [](const fs::path& d) {
         files({})(d);
         fifo(d / "log.csv");
       },
       ident, {"log.csv", "not a regular file"}},
      {"LogPlusMinus", files({{"log.csv", id_log(3, "x_m", "+-0.05")}}), ident,
       {"log.csv", "row 5", "x_m", "\"+-0.05\""}},
      {"LogInfTension", files({{"log.csv", id_log(4, "t3_N", "inf")}}), ident,
       {"log.csv", "row 6", "t3_N", "\"inf\""}},
      {"LogHex", files({{"log.csv", id_log(0, "y_m", "0x1p3")}}), ident,
       {"log.csv", "row 2", "y_m", "\"0x1p3\""}},
      {"LogTimesBackwards", files({{"log.csv", id_log(5, "t_s", "0")}}), ident,
       {"log.csv", "row 7", "t_s", "got 0"}},
      {"LogHugeFinite", files({{"log.csv", id_log(6, "x_m", "1e308")}}), ident,
       {"log.csv", "row", "x_m", "not finite"}},
      {"LogMissingLengths", files({{"log.csv", id_log()}}), ident + "--fit calibration",
       {"log.csv", "missing column", "L1_m"}},
      {"LogQuaternion", files({{"log.csv", id_log(2, "qw", "2")}}), ident,
       {"log.csv", "row 4", "qw", "|q| = 2"}},
      {"LogEmpty", files({{"log.csv", ""}}), ident, {"log.csv", "no header"}},
      // --- journal (the tampered line is named by file and line) -----------------------------
      {"JournalRunIdString", journal(0, R"({"run_id": "abc", "status": "ok"})"),
       "study spec.json --out out --quiet", {"journal.jsonl", "line"}},
      {"JournalRunIdMissing", journal(0, R"({"status": "ok"})"),
       "study spec.json --out out --quiet", {"journal.jsonl", "line"}},
      {"JournalRunIdNegative", journal(0, R"({"run_id": -3})"),
       "study spec.json --out out --quiet", {"journal.jsonl", "line"}},
      {"JournalHeaderNumber", journal(1, R"({"spec_hash": 5})"),
       "study spec.json --out out --quiet", {"journal.jsonl", "line"}},
      {"JournalHeaderArray", journal(1, "[1, 2]"), "study spec.json --out out --quiet",
       {"journal.jsonl", "line"}},
      // --- command-line options --------------------------------------------------------------
      {"ExciteDurationInf", files({}),
       "identify --robot robot.json --excite x.csv --duration inf", {"--duration", "\"inf\""}},
      {"ExciteDurationHuge", files({}),
       "identify --robot robot.json --excite x.csv --duration 1e300", {"--duration", "1e+300"}},
      {"ExciteRateNan", files({}), "identify --robot robot.json --excite x.csv --rate nan",
       {"--rate", "\"nan\""}},
      {"ThreadsWrap", files({{"spec.json", study()}}), "study spec.json --threads 4294967297",
       {"--threads", "4294967297"}},
      {"ThreadsNegative", files({{"spec.json", study()}}), "study spec.json --threads -1",
       {"--threads", "0..4096", "\"-1\""}},
      {"IdentThreadsFloat", files({{"log.csv", id_log()}}), ident + "--threads 1e3",
       {"--threads", "\"1e3\""}},
      {"IdentWindowZero", files({{"log.csv", id_log()}}), ident + "--window 0",
       {"--window", "\"0\""}},
      {"IdentSeedNegative", files({}), "identify --robot robot.json --excite x.csv --seed -1",
       {"--seed", "\"-1\""}},
      {"IdentSeedBlank", files({}), "identify --robot robot.json --excite x.csv --seed ' 7'",
       {"--seed", "\" 7\""}},
      {"WorkspaceHugeGrid", files({}), ws + "--n 100000,100000,100000",
       {"--n", "100000,100000,100000"}},
      {"WorkspaceZeroCount", files({}), ws + "--n 0,1,1", {"--n", "0,1,1"}},
      {"WorkspaceFractionalCount", files({}), ws + "--n 2.5,2,2", {"--n", "2.5,2,2"}},
      {"WorkspaceForceNegative", files({}), ws + "--force -10", {"--force", "-10"}},
      {"WorkspaceMomentNan", files({}), ws + "--moment nan", {"--moment", "nan"}},
      {"WorkspaceLoAboveHi", files({}), ws + "--lo 1,0,0 --hi 0,1,1", {"--lo", "--hi", "x", "1"}},
      {"WorkspacePlusMinus", files({}), ws + "--lo +-0.05,0,0", {"--lo", "+-0.05,0,0"}},
      {"WorkspaceTwoNumbers", files({}), ws + "--hi 1,2", {"--hi", "\"1,2\""}},
      {"WorkspaceInfCorner", files({}), ws + "--hi inf,1,1", {"--hi", "inf,1,1"}},
      {"WorkspaceNRot", files({}), ws + "--mode orientation --n-rot 1000",
       {"--n-rot", "\"1000\""}},
      {"SimulateDtTiny", files({{"scen.json", scenario()}}), sim + "--dt 1e-300",
       {"--dt", "1e-300"}},
      {"SimulateDtInf", files({{"scen.json", scenario()}}), sim + "--dt inf", {"--dt", "\"inf\""}},
      {"StabilityPosesWrap", files({{"scen.json", scenario()}}),
       "stability scen.json --poses 4294967297", {"--poses", "4294967297"}},
      {"ShardHuge", files({{"spec.json", study()}}),
       "study spec.json --shard 1/99999999999999999999", {"--shard", "99999999999999999999"}},
      {"NonUtf8Out", files({{"scen.json", scenario()}}), sim + "--out \"$(printf 'o\\377')\"",
       {"--out", "not valid UTF-8", "\\xFF"}},
      {"NonUtf8Positional", files({}), "robot \"$(printf 'r\\377.json')\"",
       {"argument 2", "not valid UTF-8", "\\xFF"}},
  };
}

const std::vector<Case>& all_cases() {
  static const std::vector<Case> c = cases();
  return c;
}

class HostileInput : public ::testing::TestWithParam<std::size_t> {
 protected:
  void SetUp() override {
    dir_ = cdpr::test::process_temp_path("cdpr_hostile_" + all_cases()[GetParam()].name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_P(HostileInput, EndsInAClearError) {
  const Case c = all_cases()[GetParam()];
  c.setup(dir_);
  if (HasFatalFailure()) return;
  // The hang guard: `timeout` ends a run after 20 s with status 124.
  const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
  const std::string cmd = "cd '" + dir_.string() + "' && timeout 20 '" + CDPR_CLI + "' " + c.args +
                          " >'" + out.string() + "' 2>'" + err.string() + "'";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string stderr_text = read_file(err);
  ASSERT_TRUE(WIFEXITED(rc)) << c.args;
  const int code = WEXITSTATUS(rc);
  EXPECT_NE(code, 0) << "accepted: " << c.args << "\n" << read_file(out);
  EXPECT_NE(code, 124) << "hang: " << c.args;
  EXPECT_LT(code, 124) << "killed by a signal (status " << code << "): " << c.args << "\n"
                       << stderr_text;  // the shell reports a signal as 128 + n
  EXPECT_LT(wall, 10.0) << c.args;
  for (const std::string& e : c.expect)
    EXPECT_NE(stderr_text.find(e), std::string::npos)
        << "stderr lacks \"" << e << "\" (status " << code << "): " << stderr_text.substr(0, 2000);
}

INSTANTIATE_TEST_SUITE_P(Cases, HostileInput, ::testing::Range<std::size_t>(0, all_cases().size()),
                         [](const ::testing::TestParamInfo<std::size_t>& i) {
                           return all_cases()[i.param].name;
                         });

// The unmodified inputs the cases start from are accepted, so each case fails by its one
// hostile part.
TEST(HostileInputLimits, BaselinesAreAccepted) {
  const fs::path d = cdpr::test::process_temp_path("cdpr_hostile_baselines");
  fs::remove_all(d);
  fs::create_directories(d);
  files({{"scen.json", scenario()},
         {"csv.json", scenario({{"trajectory", {{"type", "csv"}, {"path", "traj.csv"}}}})},
         {"traj.csv", traj_csv()},
         {"spec.json", study()}})(d);
  for (const std::string args :
       {"robot robot.json", "simulate scen.json --no-log --quiet --out o",
        "simulate csv.json --no-log --quiet --out o", "study spec.json --list",
        "workspace robot.json --out ws.csv --n 2,2,2 --lo -0.1,-0.1,-0.1 --hi 0.1,0.1,0.1",
        "identify --robot robot.json --excite x.csv --duration 4 --rate 100"}) {
    const cdpr::test::CliResult r = cdpr::test::run_cdpr(args, d);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
  }
  fs::remove_all(d);
}

// The limits are limits, not refusals of ordinary input: 64 levels and brackets inside strings
// and comments pass, so the depth scan counts only structure.
TEST(HostileInputLimits, DepthLimitIsExact) {
  const fs::path d = cdpr::test::process_temp_path("cdpr_hostile_depth_limit");
  fs::remove_all(d);
  fs::create_directories(d);
  fs::copy_file(kRobotFile, d / "robot.json");
  // The spec object is level 1, so the notes may hold 63 nested arrays.
  write(d / "ok.json",
        "{\"name\": \"ok\", \"base\": {\"robot\": \"robot.json\"},\n"
        "// [[[[ a comment\n\"description\": \"" +
            std::string(100, '[') + "\",\n\"report_notes\": " + nested(63) + "}");
  const cdpr::test::CliResult ok = cdpr::test::run_cdpr("study ok.json --list", d);
  EXPECT_EQ(ok.code, 0) << ok.err;
  write(d / "deep.json",
        "{\"name\": \"ok\", \"base\": {\"robot\": \"robot.json\"},\n"
        "\"report_notes\": " +
            nested(64) + "}");
  const cdpr::test::CliResult deep = cdpr::test::run_cdpr("study deep.json --list", d);
  EXPECT_EQ(deep.code, 1) << deep.err;
  EXPECT_NE(deep.err.find("deep.json: line 2"), std::string::npos) << deep.err;
  fs::remove_all(d);
}

}  // namespace
