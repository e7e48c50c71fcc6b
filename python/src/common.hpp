// Shared by the binding sources of the extension cdpr._cdpr: one bind_* function per topic,
// and the conversions between Python objects and the library's types.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cdpr/model/types.hpp"

namespace cdpr::python {

namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_model(py::module_& m);
void bind_kinematics(py::module_& m);
void bind_tension(py::module_& m);
void bind_workspace(py::module_& m);
void bind_control(py::module_& m);
void bind_sim(py::module_& m);
void bind_stability(py::module_& m);
void bind_ident(py::module_& m);
void bind_study(py::module_& m);

/// A Python dict (or any JSON-able value) as JSON, through the json module, so that numbers are
/// read back exactly. A non-finite number or an object json cannot write is a ConfigError naming
/// `source`.
nlohmann::json to_json(const py::handle& obj, const std::string& source);
/// JSON as Python objects (dicts, lists, floats...), through the json module.
py::object from_json(const nlohmann::json& j);

/// An m-vector from numpy; throws ValueError "<what>: expected 1 to 12 numbers, got n" (the
/// fixed-capacity VecM would otherwise overflow).
VecM to_vecm(const Eigen::VectorXd& v, const char* what);
/// A 6 x m matrix from numpy; throws ValueError naming `what` unless 6 rows and 1 to 12 columns.
Mat6M to_mat6m(const Eigen::MatrixXd& W, const char* what);

}  // namespace cdpr::python
