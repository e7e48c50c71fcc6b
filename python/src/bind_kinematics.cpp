// Inverse kinematics, the Jacobian and structure matrix, forward kinematics, the pose error.
#include "cdpr/kinematics/forward_kinematics.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/so3.hpp"
#include "common.hpp"

namespace cdpr::python {

void bind_kinematics(py::module_& m) {
  py::class_<KinematicsData>(m, "Kinematics", "Inverse kinematics at one pose.")
      .def_readonly("E", &KinematicsData::E, "3 x m, R b_i (world)")
      .def_readonly("l", &KinematicsData::l, "3 x m, the free segments")
      .def_readonly("L", &KinematicsData::L, "m, cable lengths (m)")
      .def_readonly("s", &KinematicsData::s, "3 x m, unit vectors")
      .def_readonly("J", &KinematicsData::J, "m x 6 Jacobian, Ldot = J xdot")
      .def_readonly("exit", &KinematicsData::exit, "3 x m, where each cable leaves its pulley")
      .def_property_readonly(
          "W", [](const KinematicsData& d) { return Mat6M(structure_matrix(d)); },
          "6 x m structure matrix W = -J^T");
  m.def(
      "inverse_kinematics",
      [](const RobotModel& robot, const Pose& pose) {
        KinematicsData d(robot);
        inverse_kinematics(robot, pose, d);
        return d;
      },
      py::arg("robot"), py::arg("pose"));
  m.def("cable_lengths", &cable_lengths, py::arg("robot"), py::arg("pose"));
  m.def("pose_error", &pose_error, py::arg("desired"), py::arg("actual"),
        "[p_d - p; log(R_d R^T)] (m, rad)");

  py::class_<FkResult>(m, "FkResult")
      .def_property_readonly("status", [](const FkResult& r) { return to_string(r.status); })
      .def_readonly("pose", &FkResult::pose)
      .def_readonly("rms_residual_m", &FkResult::rms_residual_m)
      .def_readonly("iterations", &FkResult::iterations)
      .def_readonly("time_us", &FkResult::time_us)
      .def("__repr__", [](const FkResult& r) {
        return std::string("FkResult(") + to_string(r.status) + ", " +
               std::to_string(r.iterations) + " iterations)";
      });
  m.def(
      "forward_kinematics",
      [](const RobotModel& robot, const Eigen::VectorXd& lengths, const Pose& guess,
         const std::string& solver, int max_iterations, double residual_tolerance_m) {
        FkOptions o;
        o.max_iterations = max_iterations;
        o.residual_tolerance_m = residual_tolerance_m;
        std::string why;
        if (!o.Validate(&why)) throw std::invalid_argument("forward_kinematics: " + why);
        const VecM L = to_vecm(lengths, "lengths");
        if (solver == "lm") return forward_kinematics_lm(robot, L, guess, o);
        if (solver == "ceres") return forward_kinematics(robot, L, guess, o);
        throw std::invalid_argument("solver: expected \"lm\" or \"ceres\", got \"" + solver + "\"");
      },
      py::arg("robot"), py::arg("lengths"), py::arg("guess") = Pose(), py::arg("solver") = "lm",
      py::arg("max_iterations") = 50, py::arg("residual_tolerance_m") = 1e-7,
      "the pose from the m cable lengths; see FkResult.status");
}

}  // namespace cdpr::python
