// The tension-method registry, by name, and the other registries' name lists.
#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/disturbance.hpp"
#include "cdpr/dynamics/dynamics.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "cdpr/trajectory/trajectory.hpp"
#include "common.hpp"

namespace cdpr::python {

namespace {

TensionBounds bounds_of(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, int m) {
  TensionBounds b(to_vecm(lo, "t_min"), to_vecm(hi, "t_max"));
  if (b.lo.size() != m || b.hi.size() != m)
    throw std::invalid_argument("t_min, t_max: expected " + std::to_string(m) +
                                " numbers each (one per column of W), got " +
                                std::to_string(b.lo.size()) + " and " +
                                std::to_string(b.hi.size()));
  return b;
}

template <class Registry>
py::list entries_of(const Registry& r) {
  py::list out;
  for (const auto* e : r.entries()) {
    py::dict d;
    d["name"] = e->name;
    d["description"] = e->description;
    out.append(d);
  }
  return out;
}

}  // namespace

void bind_tension(py::module_& m) {
  py::class_<TdResult>(m, "TdResult", "What a tension distribution reports.")
      .def_property_readonly("status", [](const TdResult& r) { return to_string(r.status); })
      .def_property_readonly("success", [](const TdResult& r) { return td_success(r.status); })
      .def_readonly("residual_N", &TdResult::residual_N)
      .def_readonly("iterations", &TdResult::iterations)
      .def_readonly("bound_violation_N", &TdResult::bound_violation_N)
      .def("__repr__",
           [](const TdResult& r) { return std::string("TdResult(") + to_string(r.status) + ")"; });

  m.def(
      "tension_methods", [] { return tension_method_registry().names(); },
      "names of the tension-distribution methods, in listing order");
  m.def("_tension_method_entries", [] {
    py::list out = entries_of(tension_method_registry());
    const auto entries = tension_method_registry().entries();
    for (std::size_t k = 0; k < entries.size(); ++k)
      out[k].cast<py::dict>()["realtime"] = entries[k]->realtime;
    return out;
  });
  m.def(
      "controllers", [] { return controller_registry().names(); },
      "names of the registered controllers (built-ins and Python ones)");
  m.def("_controller_entries", [] { return entries_of(controller_registry()); });
  m.def("trajectory_types", [] { return trajectory_registry().names(); });
  m.def("disturbance_types", [] { return disturbance_registry().names(); });
  m.def("cable_models", [] { return cable_model_registry().names(); });

  m.def(
      "distribute_tensions",
      [](const std::string& method, const Eigen::MatrixXd& W, const Vec6& F,
         const Eigen::VectorXd& t_min, const Eigen::VectorXd& t_max) {
        const TensionMethodEntry& e = tension_method_registry().at(method);
        const Mat6M W6 = to_mat6m(W, "W");
        const TensionBounds b = bounds_of(t_min, t_max, static_cast<int>(W6.cols()));
        VecM t;
        const TdResult r = e.solve(W6, F, b, t);
        return py::make_tuple(Eigen::VectorXd(t), r);
      },
      py::arg("method"), py::arg("W"), py::arg("F"), py::arg("t_min"), py::arg("t_max"),
      "t with W t = F within [t_min, t_max] by the named method: (t, TdResult)");
  m.def(
      "guard_tensions",
      [](const Eigen::MatrixXd& W, const Eigen::VectorXd& t, const Eigen::VectorXd& t_min,
         const Eigen::VectorXd& t_max) {
        const Mat6M W6 = to_mat6m(W, "W");
        const TensionBounds b = bounds_of(t_min, t_max, static_cast<int>(W6.cols()));
        VecM tt = to_vecm(t, "t");
        const TdResult r = guard_tensions(W6, b, tt);
        return py::make_tuple(Eigen::VectorXd(tt), r);
      },
      py::arg("W"), py::arg("t"), py::arg("t_min"), py::arg("t_max"),
      "t + dt with W dt = 0 and |dt| least within the bounds: (t, TdResult)");
  m.def(
      "tension_slack",
      [](const Eigen::MatrixXd& W, const Vec6& F, const Eigen::VectorXd& t_min,
         const Eigen::VectorXd& t_max) {
        const Mat6M W6 = to_mat6m(W, "W");
        return tension_slack(W6, F, bounds_of(t_min, t_max, static_cast<int>(W6.cols())));
      },
      py::arg("W"), py::arg("F"), py::arg("t_min"), py::arg("t_max"),
      "largest s with W t = F, t_min + s <= t <= t_max - s (N)");
}

}  // namespace cdpr::python
