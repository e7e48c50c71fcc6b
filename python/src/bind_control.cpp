// Controllers written in Python: a subclass of cdpr.Controller (the trampoline below) registered
// under a name with cdpr.register_controller(name, factory), then usable in scenarios and
// studies like a built-in. The registry's make is a plain function pointer, so one C++ function
// serves every Python controller and finds its factory by config.type.
#include <map>
#include <memory>
#include <string>

#include "cdpr/control/controller.hpp"
#include "common.hpp"

namespace cdpr::python {

namespace {

// The trampoline, and the publicist of the base class's protected building blocks (their
// `using` makes them callable from the bindings).
class PyController : public Controller {
 public:
  PyController(const RobotModel& model, const ControllerConfig& config)
      : Controller(model, config) {}

  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    // The simulator may run with the GIL released (Simulator.run(), studies).
    py::gil_scoped_acquire gil;
    const py::function f = py::get_override(static_cast<const Controller*>(this), "compute");
    if (!f) throw std::runtime_error("cdpr.Controller subclass: compute(y, ref) is not defined");
    const py::object r = f(py::cast(&y, py::return_value_policy::reference),
                           py::cast(&ref, py::return_value_policy::reference));
    // compute() returns finish() (our out_, nothing to copy), another ControlOutput, or the
    // tensions alone.
    if (py::isinstance<ControlOutput>(r)) {
      const auto& o = r.cast<const ControlOutput&>();
      if (&o != &out_) out_ = o;
    } else {
      const VecM t = to_vecm(r.cast<Eigen::VectorXd>(), "compute() result");
      if (t.size() != model_->num_cables())
        throw std::invalid_argument("compute() result: expected " +
                                    std::to_string(model_->num_cables()) + " tensions, got " +
                                    std::to_string(t.size()));
      out_.tensions_N = t;
      out_.td_tensions_N = t;
      out_.flags = 0;
    }
    return out_;
  }
  void reset() override {
    py::gil_scoped_acquire gil;
    PYBIND11_OVERRIDE(void, Controller, reset, );
  }
  bool check_period(double period_s, std::string* why) const override {
    py::gil_scoped_acquire gil;
    if (const py::function f =
            py::get_override(static_cast<const Controller*>(this), "check_period")) {
      // Python: check_period(period_s) -> None if fine, else the reason (a str).
      const py::object r = f(period_s);
      if (r.is_none()) return true;
      if (why) *why = py::str(r);
      return false;
    }
    return true;
  }

  void base_reset() { Controller::reset(); }
  using Controller::add_idc_feedforward;
  using Controller::add_joint_pd;
  using Controller::advance_clock;
  using Controller::begin_step;
  using Controller::distribute;
  using Controller::finish;
  using Controller::gravity_wrench;
  ControlOutput& output() { return out_; }
  Eigen::VectorXd& state() { return state_; }
  void add_workspace_pd_to(const Measurement& y, const Reference& ref, Vec6& F) const {
    add_workspace_pd(y, ref, F);
  }
  void add_workspace_pd_e(const Vec6& e, const Vec6& edot, Vec6& F) const {
    add_workspace_pd(e, edot, F);
  }
};

// Every cdpr.Controller is a PyController (py::init_alias), so the bindings may downcast.
PyController& py_of(Controller& c) { return static_cast<PyController&>(c); }
const PyController& py_of(const Controller& c) { return static_cast<const PyController&>(c); }

// What the simulator owns: a C++ controller that keeps the Python object alive and forwards
// to it. (The Python object owns its C++ part, so it cannot be handed over itself.)
class PythonControllerHandle final : public Controller {
 public:
  PythonControllerHandle(const RobotModel& model, const ControllerConfig& config, py::object obj)
      : Controller(model, config), obj_(std::move(obj)), inner_(obj_.cast<Controller*>()) {}
  ~PythonControllerHandle() override {
    py::gil_scoped_acquire gil;
    obj_ = py::object();
  }
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    return inner_->compute(y, ref);
  }
  void reset() override {
    Controller::reset();
    inner_->reset();
  }
  bool check_period(double period_s, std::string* why) const override {
    return inner_->check_period(period_s, why);
  }

 private:
  py::object obj_;
  Controller* inner_;
};

// Name -> Python factory. Deliberately leaked: Python objects must not be released after the
// interpreter is gone (static destructors run after it). Read and written with the GIL held.
std::map<std::string, py::object>& factories() {
  static auto* f = new std::map<std::string, py::object>();
  return *f;
}

std::unique_ptr<Controller> make_python_controller(const RobotModel& model,
                                                   const ControllerConfig& config) {
  py::gil_scoped_acquire gil;
  const auto it = factories().find(config.type);
  if (it == factories().end())
    throw ConfigError("controller \"" + config.type + "\": no Python factory registered");
  py::object obj = it->second(py::cast(&model, py::return_value_policy::reference), config);
  if (!py::isinstance<Controller>(obj))
    throw ConfigError("controller \"" + config.type +
                      "\": the factory must return a cdpr.Controller subclass instance, got " +
                      std::string(py::str(py::type::of(obj))));
  if (py::cast<const Controller&>(obj).model().num_cables() != model.num_cables())
    throw ConfigError("controller \"" + config.type +
                      "\": the factory must build the controller on the model it is given");
  return std::make_unique<PythonControllerHandle>(model, config, std::move(obj));
}

}  // namespace

void bind_control(py::module_& m) {
  py::class_<Measurement>(m, "Measurement", "What a controller is given.")
      .def(py::init<>())
      .def_readwrite("pose", &Measurement::pose)
      .def_readwrite("twist", &Measurement::twist)
      .def_property(
          "L", [](const Measurement& y) { return Eigen::VectorXd(y.L); },
          [](Measurement& y, const Eigen::VectorXd& v) { y.L = to_vecm(v, "L"); })
      .def_property(
          "Ldot", [](const Measurement& y) { return Eigen::VectorXd(y.Ldot); },
          [](Measurement& y, const Eigen::VectorXd& v) { y.Ldot = to_vecm(v, "Ldot"); });

  py::class_<ControlOutput>(m, "ControlOutput", "A controller's command and diagnostics.")
      .def_property_readonly("tensions_N",
                             [](const ControlOutput& o) { return Eigen::VectorXd(o.tensions_N); })
      .def_property_readonly(
          "td_tensions_N", [](const ControlOutput& o) { return Eigen::VectorXd(o.td_tensions_N); })
      .def_readonly("wrench_request", &ControlOutput::wrench_request)
      .def_readonly("td", &ControlOutput::td)
      .def_readonly("flags", &ControlOutput::flags);

  // Python subclasses call these as self.begin_step(y, ref, True) etc. Vec6 arguments are
  // numpy copies, so the in-place `F +=` of C++ is returned instead: F = add_workspace_pd(...).
  py::class_<Controller, PyController>(m, "Controller",
                                       "Base class of controllers written in Python.")
      .def(py::init_alias<const RobotModel&, const ControllerConfig&>(), py::arg("model"),
           py::arg("config"))
      .def(
          "reset", [](Controller& c) { py_of(c).base_reset(); },
          "clears the distribution workspace and the clock; overrides must call it")
      .def("begin_step", &PyController::begin_step, py::arg("y"), py::arg("ref"),
           py::arg("uses_pose"))
      .def("gravity_wrench", &PyController::gravity_wrench, py::arg("y"), py::arg("ref"),
           py::arg("uses_pose"))
      .def(
          "add_workspace_pd",
          [](const Controller& c, const Measurement& y, const Reference& ref, Vec6 F) {
            py_of(c).add_workspace_pd_to(y, ref, F);
            return F;
          },
          py::arg("y"), py::arg("ref"), py::arg("F"), "F + K_pw e + K_vw edot")
      .def(
          "add_workspace_pd_error",
          [](const Controller& c, const Vec6& e, const Vec6& edot, Vec6 F) {
            py_of(c).add_workspace_pd_e(e, edot, F);
            return F;
          },
          py::arg("e"), py::arg("edot"), py::arg("F"))
      .def(
          "add_idc_feedforward",
          [](const Controller& c, const Measurement& y, const Reference& ref, Vec6 F) {
            py_of(c).add_idc_feedforward(y, ref, F);
            return F;
          },
          py::arg("y"), py::arg("ref"), py::arg("F"), "F + M^ xddot_d (+ Coriolis)")
      .def("distribute", &PyController::distribute, py::arg("F"))
      .def("add_joint_pd", &PyController::add_joint_pd, py::arg("y"), py::arg("ref"))
      .def("finish", &PyController::finish, py::return_value_policy::reference_internal)
      .def("advance_clock", &PyController::advance_clock, py::arg("ref"))
      .def_property_readonly(
          "output", [](Controller& c) -> ControlOutput& { return py_of(c).output(); },
          py::return_value_policy::reference_internal)
      .def_property(
          "internal_state", [](Controller& c) { return py_of(c).state(); },
          [](Controller& c, const Eigen::VectorXd& s) { py_of(c).state() = s; })
      .def_property_readonly("config", &Controller::config, py::return_value_policy::copy)
      .def_property_readonly("model", &Controller::model, py::return_value_policy::reference)
      .def_property_readonly("desired_kinematics", &Controller::desired_kinematics,
                             py::return_value_policy::copy);

  m.def(
      "_register_controller",
      [](const std::string& name, const py::object& factory, const std::string& description) {
        ControllerRegistry& r = controller_registry();
        if (r.find(name) && !factories().count(name))
          throw ConfigError("controller registry: \"" + name +
                            "\" is a built-in controller; choose another name");
        if (!r.find(name)) {
          ControllerEntry e;
          e.name = name;
          e.description = description.empty() ? "a controller written in Python" : description;
          e.make = &make_python_controller;
          r.add(std::move(e));
        }
        // Registering the name again replaces the factory (a notebook re-running its cell).
        factories()[name] = factory;
      },
      py::arg("name"), py::arg("factory"), py::arg("description") = "");
}

}  // namespace cdpr::python
