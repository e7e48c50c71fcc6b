// The helpers every bind_*.cpp shares (common.hpp): JSON through Python's json module, numpy
// vectors and matrices to the library's fixed-capacity types, and the exception translators.
#include "common.hpp"

#include <stdexcept>

#include "cdpr/io/atomic_file.hpp"  // WriteError
#include "cdpr/model/errors.hpp"

namespace cdpr::python {

nlohmann::json to_json(const py::handle& obj, const std::string& source) {
  const py::object dumps = py::module_::import("json").attr("dumps");
  std::string text;
  try {
    text = py::str(dumps(obj, py::arg("allow_nan") = false));
  } catch (py::error_already_set& e) {
    if (!e.matches(PyExc_ValueError) && !e.matches(PyExc_TypeError)) throw;
    // NaN, infinity or an object json cannot write: name the document, as a file's error would.
    throw ConfigError(source +
                      ": expected a JSON object of finite numbers, strings, lists and "
                      "dicts (" +
                      std::string(py::str(e.value())) + ")");
  }
  return nlohmann::json::parse(text);
}

py::object from_json(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

VecM to_vecm(const Eigen::VectorXd& v, const char* what) {
  if (v.size() < 1 || v.size() > kMaxCables)
    throw std::invalid_argument(std::string(what) + ": expected 1 to " +
                                std::to_string(kMaxCables) + " numbers, got " +
                                std::to_string(v.size()));
  return v;
}

Mat6M to_mat6m(const Eigen::MatrixXd& W, const char* what) {
  if (W.rows() != 6 || W.cols() < 1 || W.cols() > kMaxCables)
    throw std::invalid_argument(std::string(what) + ": expected a 6 x m matrix with m in 1.." +
                                std::to_string(kMaxCables) + ", got " + std::to_string(W.rows()) +
                                " x " + std::to_string(W.cols()));
  return W;
}

void bind_errors(py::module_& m) {
  // ConfigError is a ValueError (bad input), with the library's message unchanged, as the CLI
  // prints it. OptionError (a bad option of a registry entry) is a ConfigError, so it is
  // registered after it: pybind11 tries the translators last-registered first.
  const auto& config_error =
      py::register_exception<ConfigError>(m, "ConfigError", PyExc_ValueError);
  py::register_exception<OptionError>(m, "OptionError", config_error.ptr());
  py::register_exception<WriteError>(m, "WriteError", PyExc_OSError);
}

}  // namespace cdpr::python
