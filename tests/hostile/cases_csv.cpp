// Hostile CSV inputs: trajectory files and identification logs, named by file, row and column.
#include "hostile.hpp"

namespace cdpr::hostile {

std::vector<Case> csv_cases() {
  const std::string& sim = kSim;
  const std::string ident = "identify log.csv --robot robot.json --out est.json ";
  const json traj = {{"trajectory", {{"type", "csv"}, {"path", "traj.csv"}}}};
  auto csv_case = [&](const std::string& csv) {
    return files({{"scen.json", scenario(traj)}, {"traj.csv", csv}});
  };
  return {
      // A run starts at t = 0: a path wholly before it would be held at its end, never followed.
      {"CsvTimesNegative",
       csv_case(
           "t,x,y,z,qw,qx,qy,qz\n-3,0,0,0,1,0,0,0\n-2,0.01,0,0,1,0,0,0\n-1,0.02,0,0,1,0,0,0\n"),
       sim,
       {"traj.csv", "row 2", "t:", ">= 0 s", "-3"}},
      {"CsvFirstTimeNegative",
       csv_case(traj_csv(0, 0, "-0.5")),
       sim,
       {"traj.csv", "row 2", "t:", "-0.5"}},
      {"CsvDevZero",
       files({{"scen.json", scenario({{"trajectory", {{"type", "csv"}, {"path", "/dev/zero"}}}})}}),
       sim,
       {"/dev/zero", "trajectory.path", "not a regular file"}},
      {"CsvFifo",
       [](const fs::path& d) {
         files({{"scen.json", scenario({{"trajectory", {{"type", "csv"}, {"path", "t.csv"}}}})}})(
             d);
         fifo(d / "t.csv");
       },
       sim,
       {"t.csv", "not a regular file"}},
      {"CsvHuge",
       [](const fs::path& d) {
         files({{"scen.json", scenario({{"trajectory", {{"type", "csv"}, {"path", "t.csv"}}}})}})(
             d);
         sparse(d / "t.csv", 9ull << 30);
       },
       sim,
       {"t.csv", "9663676416 bytes"}},
      {"CsvPlusMinus",
       csv_case(traj_csv(1, 1, "+-0.05")),
       sim,
       {"traj.csv", "row 3", "x", "\"+-0.05\""}},
      {"CsvHex", csv_case(traj_csv(2, 2, "0x10")), sim, {"traj.csv", "row 4", "y", "\"0x10\""}},
      {"CsvInf", csv_case(traj_csv(0, 3, "inf")), sim, {"traj.csv", "row 2", "z", "got inf"}},
      {"CsvNan", csv_case(traj_csv(3, 0, "nan")), sim, {"traj.csv", "row 5", "t", "got nan"}},
      {"CsvOutOfRange",
       csv_case(traj_csv(1, 1, "1e999")),
       sim,
       {"traj.csv", "row 3", "x", "\"1e999\""}},
      {"CsvInnerBlank", csv_case(traj_csv(1, 1, "1 2")), sim, {"traj.csv", "row 3", "\"1 2\""}},
      {"CsvHugeFinite",
       csv_case(traj_csv(2, 1, "1e308")),
       sim,
       {"traj.csv", "rows", "x", "not finite"}},
      // No t_end_s: the run ends with the trajectory, at t = 1e300 s.
      {"CsvEndsAt1e300",
       files({{"scen.json", scenario({{"trajectory", traj["trajectory"]},
                                      {"simulator", {{"t_end_s", nullptr}}}})},
              {"traj.csv", traj_csv(3, 0, "1e300")}}),
       sim,
       {"traj.csv", "1e+300"}},
      {"CsvTimesBackwards",
       csv_case(traj_csv(2, 0, "0.1")),
       sim,
       {"traj.csv", "row 4", "t", "0.1"}},
      {"CsvQuaternion",
       csv_case(traj_csv(1, 4, "0.5")),
       sim,
       {"traj.csv", "row 3", "qw", "norm 0.5"}},
      {"CsvMissingColumn",
       csv_case("t,x,y,z,qw,qx,qy\n0,0,0,0,1,0,0\n1,0,0,0,1,0,0\n"),
       sim,
       {"traj.csv", "missing columns", "qz"}},
      {"CsvShortRow",
       csv_case(traj_csv() + "3,0,0\n"),
       sim,
       {"traj.csv", "row 6", "expected 8 values, got 3"}},
      {"CsvSmoothingNegative",
       files({{"scen.json",
               scenario({{"trajectory",
                          {{"type", "csv"}, {"path", "traj.csv"}, {"smoothing_s3", -1}}}})},
              {"traj.csv", traj_csv()}}),
       sim,
       {"scen.json", "smoothing_s3", "-1"}},
      {"LogDevZero",
       files({}),
       "identify /dev/zero --robot robot.json --out est.json",
       {"/dev/zero", "not a regular file"}},
      {"LogFifo",
       [](const fs::path& d) {
         files({})(d);
         fifo(d / "log.csv");
       },
       ident,
       {"log.csv", "not a regular file"}},
      {"LogPlusMinus",
       files({{"log.csv", id_log(3, "x_m", "+-0.05")}}),
       ident,
       {"log.csv", "row 5", "x_m", "\"+-0.05\""}},
      {"LogInfTension",
       files({{"log.csv", id_log(4, "t3_N", "inf")}}),
       ident,
       {"log.csv", "row 6", "t3_N", "\"inf\""}},
      {"LogHex",
       files({{"log.csv", id_log(0, "y_m", "0x1p3")}}),
       ident,
       {"log.csv", "row 2", "y_m", "\"0x1p3\""}},
      {"LogTimesBackwards",
       files({{"log.csv", id_log(5, "t_s", "0")}}),
       ident,
       {"log.csv", "row 7", "t_s", "got 0"}},
      {"LogHugeFinite",
       files({{"log.csv", id_log(6, "x_m", "1e308")}}),
       ident,
       {"log.csv", "row", "x_m", "not finite"}},
      {"LogMissingLengths",
       files({{"log.csv", id_log()}}),
       ident + "--fit calibration",
       {"log.csv", "missing column", "L1_m"}},
      {"LogQuaternion",
       files({{"log.csv", id_log(2, "qw", "2")}}),
       ident,
       {"log.csv", "row 4", "qw", "|q| = 2"}},
      {"LogEmpty", files({{"log.csv", ""}}), ident, {"log.csv", "no header"}},
  };
}

}  // namespace cdpr::hostile
