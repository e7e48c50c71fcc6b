// The Python package's overhead (built with CDPR_PYTHON): the interpreter is embedded and
// imports cdpr from the build tree. Pairs of the same work from C++ and from Python:
//   HelixRun      the paper helix (4.5 s, h = 5e-5 s, continuous, no log): Simulator.run()
//                 against Simulator::run(); target: within 5 %.
//   Step          1000 step() calls (continuous: one RK4 step each) in a Python loop against a
//                 C++ loop; target: at most 2 us per call above C++ (counter per_step).
//   Step/py_idc   the same with the built-in IDC written in Python (examples/python/python_idc.py):
//   the cost of
//                 a Python controller is (py_idc - idc) / 4 per call (4 RK4 stages per step).
#include <benchmark/benchmark.h>
#include <pybind11/embed.h>

#include <string>

#include "cdpr/io/scenario_json.hpp"
#include "cdpr/sim/simulator.hpp"

namespace py = pybind11;

namespace {

const std::string kHelix = std::string(CDPR_SOURCE_DIR) + "/studies/scenarios/paper_helix.json";
constexpr int kSteps = 1000;

// Python helpers, defined once in __main__.
const char* kPython = R"(
import sys
sys.path[:0] = [PYDIR, SOURCE_DIR + "/examples/python"]
import cdpr
from python_idc import PythonIdc

cdpr.register_controller("py_idc", PythonIdc)

def helix_scenario(controller=None):
    sc = cdpr.load_scenario(HELIX)
    sc.sim.log_rate_hz = 0
    if controller:
        sc.controller.type = controller
    return sc

def run_helix(sc):
    return cdpr.Simulator(sc).run()

def step_loop(sim, n):
    step = sim.step
    if sim.done:
        sim.reset()
    for _ in range(n):
        step()
)";

cdpr::Scenario cpp_helix(const std::string& controller) {
  cdpr::Scenario sc = cdpr::load_scenario(kHelix);
  sc.sim.log_rate_hz = 0;
  sc.controller.type = controller;
  return sc;
}

py::object main_ns() { return py::module_::import("__main__").attr("__dict__"); }

void BM_HelixRun_Cpp(benchmark::State& st) {
  const cdpr::Scenario sc = cpp_helix("integrated");
  for (auto _ : st) {
    cdpr::Simulator sim(sc);
    benchmark::DoNotOptimize(sim.run());
  }
}
BENCHMARK(BM_HelixRun_Cpp)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_HelixRun_Python(benchmark::State& st) {
  const py::object ns = main_ns();
  const py::object sc = ns["helix_scenario"]();
  const py::object run = ns["run_helix"];
  for (auto _ : st) benchmark::DoNotOptimize(run(sc).ptr());
}
BENCHMARK(BM_HelixRun_Python)->Unit(benchmark::kMillisecond)->Iterations(1);

void step_counter(benchmark::State& st) {
  // Seconds per step() (printed with its SI prefix: "3.6u" is 3.6 us).
  st.counters["per_step"] =
      benchmark::Counter(kSteps * static_cast<double>(st.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_Step_Cpp(benchmark::State& st, const std::string& controller) {
  cdpr::Simulator sim(cpp_helix(controller));
  for (auto _ : st) {
    if (sim.done()) sim.reset();
    for (int k = 0; k < kSteps; ++k) sim.step();
  }
  step_counter(st);
}
BENCHMARK_CAPTURE(BM_Step_Cpp, idc, std::string("idc"))->Unit(benchmark::kMicrosecond);

void BM_Step_Python(benchmark::State& st, const std::string& controller) {
  const py::object ns = main_ns();
  const py::object sim = ns["cdpr"].attr("Simulator")(ns["helix_scenario"](controller));
  const py::object loop = ns["step_loop"];
  for (auto _ : st) loop(sim, kSteps);
  step_counter(st);
}
BENCHMARK_CAPTURE(BM_Step_Python, idc, std::string("idc"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Step_Python, py_idc, std::string("py_idc"))->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  py::scoped_interpreter interpreter;
  {
    const py::object ns = main_ns();
    ns["PYDIR"] = CDPR_PYTHON_DIR;
    ns["HELIX"] = kHelix;
    ns["SOURCE_DIR"] = CDPR_SOURCE_DIR;
    py::exec(kPython, ns);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
