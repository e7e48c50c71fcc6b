// The Simulator stepped from Python or run to the end (GIL released), and its result: the
// metrics as in metrics.json and the log as numpy columns named as in log.csv.
#include <atomic>
#include <cmath>
#include <vector>

#include "cdpr/io/sim_output.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cdpr/sim/simulator.hpp"
#include "common.hpp"

namespace cdpr::python {

namespace {

struct PyResult {
  SimResult r;
  int m = 0;  ///< cables, for the log's columns
};

// The log as write_log_csv writes it (same names, same conversions: quaternions from the
// rotation matrices, rotation errors in degrees), one float64 array per column; `clipped` is
// bool and `flags` uint32.
py::dict log_columns(const PyResult& res) {
  constexpr double kRadToDeg = 180.0 / M_PI;
  const std::vector<LogRow>& log = res.r.log;
  const auto n = static_cast<py::ssize_t>(log.size());
  std::vector<std::string> names = {"t_s", "xd_m", "yd_m", "zd_m", "qwd",     "qxd",     "qyd",
                                    "qzd", "x_m",  "y_m",  "z_m",  "qw",      "qx",      "qy",
                                    "qz",  "ex_m", "ey_m", "ez_m", "erx_deg", "ery_deg", "erz_deg"};
  const int m = res.m;
  for (int i = 1; i <= m; ++i) names.push_back("L" + std::to_string(i) + "_m");
  for (int i = 1; i <= m; ++i) names.push_back("t" + std::to_string(i) + "_N");
  for (int i = 1; i <= m; ++i) names.push_back("ta" + std::to_string(i) + "_N");
  std::vector<py::array_t<double>> cols;
  std::vector<double*> ptr;
  for (std::size_t c = 0; c < names.size(); ++c) {
    cols.emplace_back(n);
    ptr.push_back(cols.back().mutable_data());
  }
  py::array_t<bool> clipped(n);
  py::array_t<std::uint32_t> flags(n);
  bool* cl = clipped.mutable_data();
  std::uint32_t* fl = flags.mutable_data();
  for (py::ssize_t k = 0; k < n; ++k) {
    const LogRow& row = log[static_cast<std::size_t>(k)];
    const Quat qd(row.desired.R_world_platform), qa(row.actual.R_world_platform);
    std::size_t c = 0;
    ptr[c++][k] = row.t_s;
    for (int a = 0; a < 3; ++a) ptr[c++][k] = row.desired.p_world[a];
    for (double v : {qd.w(), qd.x(), qd.y(), qd.z()}) ptr[c++][k] = v;
    for (int a = 0; a < 3; ++a) ptr[c++][k] = row.actual.p_world[a];
    for (double v : {qa.w(), qa.x(), qa.y(), qa.z()}) ptr[c++][k] = v;
    for (int a = 0; a < 6; ++a) ptr[c++][k] = a < 3 ? row.error[a] : row.error[a] * kRadToDeg;
    for (int i = 0; i < m; ++i) ptr[c++][k] = row.L_m[i];
    for (int i = 0; i < m; ++i) ptr[c++][k] = row.tensions_N[i];
    for (int i = 0; i < m; ++i) ptr[c++][k] = row.applied_tensions_N[i];
    cl[k] = row.tension_clipped;
    fl[k] = row.flags;
  }
  py::dict d;
  for (std::size_t c = 0; c < names.size(); ++c) d[py::str(names[c])] = cols[c];
  d["clipped"] = clipped;
  d["flags"] = flags;
  return d;
}

// The Simulator and its cancellation flag (Simulator.cancel() from another Python thread).
// Everything but cancel() goes through sim(): while run() steps with the GIL released, another
// Python thread must not touch the simulator, which is not thread-safe. `running` changes only
// with the GIL held, so the check is not racy.
struct PySimulator {
  explicit PySimulator(const Scenario& sc) : sim_(sc) {}
  Simulator& sim() {
    check_idle();
    return sim_;
  }
  const Simulator& sim() const {
    check_idle();
    return sim_;
  }
  void check_idle() const {
    if (running)
      throw std::runtime_error(
          "Simulator: run() is in progress in another thread; only cancel() may be called");
  }
  Simulator sim_;
  std::atomic<bool> cancel{false};
  bool running = false;
};

// Marks a run; destroyed after the GIL is taken back.
struct Running {
  explicit Running(PySimulator& s) : s_(s) { s_.running = true; }
  ~Running() { s_.running = false; }
  Running(const Running&) = delete;
  Running& operator=(const Running&) = delete;
  PySimulator& s_;
};

PyResult result_of(PySimulator& s) {
  return {s.sim().result(), s.sim().scenario().plant_robot->num_cables()};
}

}  // namespace

void bind_sim(py::module_& m) {
  py::class_<PlantState>(m, "PlantState", "The platform's state (world frame).")
      .def_readonly("p", &PlantState::p_world)
      .def_property_readonly(
          "q",
          [](const PlantState& s) {
            const Quat& q = s.q_world_platform;
            return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
          },
          "[w, x, y, z]")
      .def_readonly("v", &PlantState::v_world)
      .def_readonly("w", &PlantState::w_world)
      .def_property_readonly("pose", &PlantState::pose)
      .def_property_readonly("twist", &PlantState::twist);

  py::class_<PyResult>(m, "Result", "What a simulation returns.")
      .def_property_readonly("status", [](const PyResult& r) { return to_string(r.r.status); })
      .def_property_readonly(
          "metrics", [](const PyResult& r) { return from_json(metrics_to_json(r.r)); },
          "as in metrics.json of `cdpr simulate`")
      .def_property_readonly("log", &log_columns, "column name -> numpy array, as in log.csv")
      .def_property_readonly("stability",
                             [](const PyResult& r) { return to_string(r.r.stability.cls); })
      .def_property_readonly("steps", [](const PyResult& r) { return r.r.steps; })
      .def_property_readonly("wall_s", [](const PyResult& r) { return r.r.wall_s; })
      .def("report", [](const PyResult& r) { return r.r.report(); })
      .def("__repr__", [](const PyResult& r) { return "Result(" + r.r.report() + ")"; });

  py::class_<PySimulator>(m, "Simulator",
                          "The closed-loop simulation as an object (docs/MODEL.md §Simulator).")
      .def(py::init<const Scenario&>(), py::arg("scenario"))
      .def("reset",
           [](PySimulator& s) {
             s.cancel = false;
             s.sim().reset();
           })
      .def(
          "step", [](PySimulator& s) { return to_string(s.sim().step()); },
          "one control period (sampled) or RK4 step (continuous): \"running\", \"finished\", "
          "\"diverged\"")
      .def(
          "run",
          [](PySimulator& s) {
            Simulator& sim = s.sim();
            {
              const Running running(s);
              py::gil_scoped_release nogil;
              sim.run(&s.cancel);
            }
            return result_of(s);
          },
          "steps to the end with the GIL released; returns the Result. Ctrl-C is seen only after "
          "it returns: stop a run from another thread with cancel()")
      .def(
          "cancel", [](PySimulator& s) { s.cancel = true; },
          "makes a run() in another thread stop within one step (status \"cancelled\")")
      .def_property_readonly("status",
                             [](const PySimulator& s) { return to_string(s.sim().status()); })
      .def_property_readonly("done", [](const PySimulator& s) { return s.sim().done(); })
      .def("result", &result_of, "the result so far (final once done)")
      .def_property_readonly("time_s", [](const PySimulator& s) { return s.sim().time_s(); })
      .def_property_readonly("end_time_s",
                             [](const PySimulator& s) { return s.sim().end_time_s(); })
      .def_property_readonly("plant_step_s",
                             [](const PySimulator& s) { return s.sim().plant_step_s(); })
      .def_property_readonly("control_period_s",
                             [](const PySimulator& s) { return s.sim().control_period_s(); })
      .def_property_readonly("plant_steps",
                             [](const PySimulator& s) { return s.sim().plant_steps(); })
      .def_property_readonly("state", [](const PySimulator& s) { return s.sim().state(); })
      .def_property_readonly("reference", [](PySimulator& s) { return s.sim().reference(); })
      .def_property_readonly("measurement",
                             [](PySimulator& s) {
                               Measurement y = s.sim().measurement();
                               y.kinematics = nullptr;  // points into the simulator
                               y.kinematics_model = nullptr;
                               return y;
                             })
      .def_property_readonly(
          "commanded_tensions",
          [](const PySimulator& s) { return Eigen::VectorXd(s.sim().commanded_tensions()); })
      .def_property_readonly(
          "applied_tensions",
          [](const PySimulator& s) { return Eigen::VectorXd(s.sim().applied_tensions()); })
      .def(
          "set_command",
          [](PySimulator& s, const Eigen::VectorXd& t) {
            s.sim().set_command(to_vecm(t, "tensions_N"));
          },
          py::arg("tensions_N"), "the host's command from the next step on (zero-order hold)")
      .def("use_internal_controller", [](PySimulator& s) { s.sim().use_internal_controller(); })
      .def_property_readonly("external_control",
                             [](const PySimulator& s) { return s.sim().external_control(); })
      .def_property_readonly(
          "num_cables",
          [](const PySimulator& s) { return s.sim().scenario().plant_robot->num_cables(); })
      .def_property_readonly("scenario", [](const PySimulator& s) { return s.sim().scenario(); });
}

}  // namespace cdpr::python
