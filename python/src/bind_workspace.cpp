// Workspace checks of poses, grid scans and the workspace volume. The scans and volumes run
// OpenMP loops in C++ with the GIL released.
#include "cdpr/model/so3.hpp"
#include "cdpr/workspace/workspace.hpp"
#include "cdpr/workspace/workspace_volume.hpp"
#include "common.hpp"

namespace cdpr::python {

namespace {

// A scan as columns (the names of write_scan_csv) plus its summary.
py::dict scan_to_dict(const ScanResult& s) {
  const auto n = static_cast<py::ssize_t>(s.rows.size());
  py::array_t<double> xyz({n, py::ssize_t{3}}), rot({n, py::ssize_t{3}}), margin(n);
  py::array_t<bool> full_rank(n), closure(n), feasible(n);
  auto X = xyz.mutable_unchecked<2>();
  auto Rv = rot.mutable_unchecked<2>();
  auto M = margin.mutable_unchecked<1>();
  auto FR = full_rank.mutable_unchecked<1>();
  auto WC = closure.mutable_unchecked<1>();
  auto FE = feasible.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const ScanRow& r = s.rows[static_cast<std::size_t>(i)];
    for (py::ssize_t a = 0; a < 3; ++a) {
      X(i, a) = r.pose.p_world[a];
      Rv(i, a) = r.rotation_vector_rad[a];
    }
    M(i) = r.capability.margin_N;
    FR(i) = r.capability.full_rank;
    WC(i) = r.capability.wrench_closure;
    FE(i) = r.capability.feasible;
  }
  py::dict d;
  d["position_m"] = xyz;
  d["rotation_vector_rad"] = rot;
  d["full_rank"] = full_rank;
  d["wrench_closure"] = closure;
  d["feasible"] = feasible;
  d["margin_N"] = margin;
  d["feasible_fraction"] = s.feasible_fraction;
  d["feasible_volume_m3"] = s.feasible_volume_m3;
  return d;
}

}  // namespace

void bind_workspace(py::module_& m) {
  py::class_<PoseCapability>(m, "PoseCapability", "What a pose can sustain.")
      .def_readonly("full_rank", &PoseCapability::full_rank)
      .def_readonly("wrench_closure", &PoseCapability::wrench_closure)
      .def_readonly("feasible", &PoseCapability::feasible)
      .def_readonly("margin_N", &PoseCapability::margin_N)
      .def_readonly("cables_outside_length", &PoseCapability::cables_outside_length)
      .def("__repr__", [](const PoseCapability& c) {
        return std::string("PoseCapability(feasible=") + (c.feasible ? "True" : "False") +
               ", margin_N=" + std::to_string(c.margin_N) + ")";
      });
  m.def(
      "evaluate_pose",
      [](const RobotModel& robot, const Pose& pose, const Vec6& disturbance) {
        KinematicsData kd(robot);
        return evaluate_pose(robot, pose, disturbance, kd);
      },
      py::arg("robot"), py::arg("pose"), py::arg("disturbance_half_range") = Vec6::Zero(),
      "wrench feasibility of gravity plus a disturbance box at the pose");
  m.def(
      "wrench_closure", [](const Eigen::MatrixXd& W) { return wrench_closure(to_mat6m(W, "W")); },
      py::arg("W"));
  m.def(
      "scan_positions",
      [](const RobotModel& robot, const Vec3& lo, const Vec3& hi, const std::array<int, 3>& counts,
         const Mat3& R, const Vec6& disturbance) {
        for (int c : counts)
          if (c < 1) throw std::invalid_argument("counts: expected 3 integers >= 1");
        ScanResult s;
        {
          py::gil_scoped_release nogil;
          s = scan_positions(robot, lo, hi, counts, R, disturbance);
        }
        return scan_to_dict(s);
      },
      py::arg("robot"), py::arg("lo"), py::arg("hi"), py::arg("counts"),
      py::arg("R") = Mat3::Identity(), py::arg("disturbance_half_range") = Vec6::Zero(),
      "grid of positions at orientation R: columns and feasible fraction / volume");
  m.def(
      "scan_orientations",
      [](const RobotModel& robot, const Vec3& p, double max_angle_rad, int n_per_axis,
         const Vec6& disturbance) {
        if (n_per_axis < 1) throw std::invalid_argument("n_per_axis: expected an integer >= 1");
        ScanResult s;
        {
          py::gil_scoped_release nogil;
          s = scan_orientations(robot, p, max_angle_rad, n_per_axis, disturbance);
        }
        return scan_to_dict(s);
      },
      py::arg("robot"), py::arg("p"), py::arg("max_angle_rad"), py::arg("n_per_axis"),
      py::arg("disturbance_half_range") = Vec6::Zero());
  m.def(
      "workspace_volume",
      [](const RobotModel& robot, const Vec3& lo, const Vec3& hi, double resolution_m,
         const Mat3& R, const Vec6& disturbance, bool interference_free) {
        if (!(resolution_m > 0.0))
          throw std::invalid_argument("resolution_m: expected a number > 0");
        for (int a = 0; a < 3; ++a)
          if (!(hi[a] > lo[a])) throw std::invalid_argument("hi: expected hi > lo on every axis");
        GridVolume g;
        {
          py::gil_scoped_release nogil;
          g = grid_volume(position_predicate(robot, R, disturbance, interference_free), lo, hi,
                          resolution_m);
        }
        py::dict d;
        d["volume_m3"] = g.volume_m3;
        d["cells"] = g.cells;
        d["inside"] = g.inside;
        d["cell_m"] = g.cell_m;
        return d;
      },
      py::arg("robot"), py::arg("lo"), py::arg("hi"), py::arg("resolution_m"),
      py::arg("R") = Mat3::Identity(), py::arg("disturbance_half_range") = Vec6::Zero(),
      py::arg("interference_free") = false,
      "feasible volume at orientation R on a grid of cells <= resolution_m (m^3)");
  m.def(
      "workspace_volume_ray",
      [](const RobotModel& robot, const Vec3& start, const Mat3& R, const Vec6& disturbance,
         int level, double step_m, double max_radius_m, double tolerance_m) {
        RayOptions o;
        o.level = level;
        o.step_m = step_m;
        o.max_radius_m = max_radius_m;
        o.tolerance_m = tolerance_m;
        RayVolume v;
        {
          py::gil_scoped_release nogil;
          v = ray_volume(position_predicate(robot, R, disturbance), start, o);
        }
        py::dict d;
        d["volume_m3"] = v.volume_m3;
        d["surface_m2"] = v.surface_m2;
        d["capped"] = v.capped;
        d["radius_m"] = v.radius_m;
        return d;
      },
      py::arg("robot"), py::arg("start"), py::arg("R") = Mat3::Identity(),
      py::arg("disturbance_half_range") = Vec6::Zero(), py::arg("level") = 3,
      py::arg("step_m") = 0.05, py::arg("max_radius_m") = 10.0, py::arg("tolerance_m") = 1e-4,
      "feasible volume and surface by rays from a start point inside (star-shaped sets)");
}

}  // namespace cdpr::python
