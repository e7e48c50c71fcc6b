// The pre-flight check of the paper's helix scenario (cold: no cache shared between iterations)
// and `cdpr setup`'s scenario for each shipped robot of studies/robots/ (gains, the path fitted
// by the 100 Hz wrench check, the RK4 step of the linearised loop).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "cdpr/io/robot_json.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/sim/preflight.hpp"
#include "cdpr/sim/setup.hpp"

namespace {

using namespace cdpr;
namespace fs = std::filesystem;

void BM_PreflightPaperHelix(benchmark::State& st) {
  const Scenario sc =
      load_scenario(std::string(CDPR_SOURCE_DIR) + "/studies/scenarios/paper_helix.json");
  for (auto _ : st) {
    // A fresh cache per iteration: every check is computed, none reused.
    PreflightCache cache;
    const Preflight p = preflight(sc, &cache, "path", "step");
    benchmark::DoNotOptimize(p.path.samples);
  }
}
BENCHMARK(BM_PreflightPaperHelix)->Unit(benchmark::kMillisecond);

void BM_SetupRobot(benchmark::State& st, const fs::path& file) {
  const RobotModel robot = load_robot(file.string());
  for (auto _ : st) {
    const SetupResult s =
        setup_scenario(robot, file.filename().string(), file.parent_path().string());
    benchmark::DoNotOptimize(s.dt_s);
  }
}

// One benchmark per robot file, BM_SetupRobot/<file stem>: a new robot is measured without an
// edit here.
const bool registered = [] {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(CDPR_SOURCE_DIR) / "studies/robots"))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files)
    benchmark::RegisterBenchmark(("BM_SetupRobot/" + f.stem().string()).c_str(), BM_SetupRobot, f)
        ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
