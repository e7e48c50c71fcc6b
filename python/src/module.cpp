// The extension module cdpr._cdpr; python/cdpr/__init__.py is the package users import.
#include "cdpr/build_info.hpp"
#include "common.hpp"

PYBIND11_MODULE(_cdpr, m) {
  using namespace cdpr::python;
  m.doc() = "Compiled core of the cdpr package (cable-driven parallel robots); import cdpr.";
  m.attr("build_git_commit") = cdpr::build_git_commit();
  bind_errors(m);
  bind_model(m);
  bind_kinematics(m);
  bind_tension(m);
  bind_workspace(m);
  bind_control(m);
  bind_sim(m);
  bind_stability(m);
  bind_ident(m);
  bind_study(m);
}
