// Poses, robots, controller configurations, trajectories and scenarios, from files or from
// Python dicts. Dicts go through the same JSON readers as the files, so their errors are the
// same ConfigError messages, naming `source` where a file would be named.
#include <memory>

#include "cdpr/io/json_view.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/io/trajectory_json.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/sim/scenario.hpp"
#include "cdpr/trajectory/trajectory.hpp"
#include "common.hpp"

namespace cdpr::python {

namespace {

// Library objects are shared read-only (shared_ptr<const T>); Python sees them without const,
// and binds no mutators.
template <class T>
std::shared_ptr<T> unconst(const std::shared_ptr<const T>& p) {
  return std::const_pointer_cast<T>(p);
}

Quat quat_from(const Eigen::Vector4d& wxyz) {
  const Quat q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  if (!(std::abs(q.norm() - 1.0) <= 1e-6))
    throw std::invalid_argument(
        "q: expected a unit quaternion [w, x, y, z] (|q| within 1e-6 of 1)");
  return q.normalized();
}

Eigen::Vector4d wxyz(const Quat& q) { return {q.w(), q.x(), q.y(), q.z()}; }

}  // namespace

void bind_model(py::module_& m) {
  py::class_<Pose>(m, "Pose",
                   "Platform pose: position p (m, world) and rotation R (world <- platform).")
      .def(py::init([](const Vec3& p, const py::object& R, const py::object& q) {
             Pose pose;
             pose.p_world = p;
             if (!R.is_none() && !q.is_none())
               throw std::invalid_argument("Pose: expected R or q, not both");
             if (!R.is_none()) pose.R_world_platform = R.cast<Mat3>();
             if (!q.is_none())
               pose.R_world_platform = quat_from(q.cast<Eigen::Vector4d>()).toRotationMatrix();
             return pose;
           }),
           py::arg("p") = Vec3::Zero(), py::arg("R") = py::none(), py::arg("q") = py::none())
      .def_readwrite("p", &Pose::p_world)
      .def_readwrite("R", &Pose::R_world_platform)
      .def_property_readonly(
          "q", [](const Pose& p) { return wxyz(Quat(p.R_world_platform)); },
          "the rotation as a unit quaternion [w, x, y, z]")
      .def("__repr__", [](const Pose& p) {
        return "Pose(p=[" + std::to_string(p.p_world.x()) + ", " + std::to_string(p.p_world.y()) +
               ", " + std::to_string(p.p_world.z()) + "], ...)";
      });

  py::class_<RobotModel, std::shared_ptr<RobotModel>>(m, "Robot",
                                                      "A validated robot model (immutable).")
      .def_property_readonly("name", &RobotModel::name)
      .def_property_readonly("num_cables", &RobotModel::num_cables)
      .def_property_readonly("frame_anchors", &RobotModel::frame_anchors, "3 x m, a_i (world, m)")
      .def_property_readonly("platform_anchors", &RobotModel::platform_anchors,
                             "3 x m, b_i (platform, m)")
      .def_property_readonly("mass_kg", &RobotModel::mass_kg)
      .def_property_readonly("inertia_kg_m2", &RobotModel::inertia_kg_m2)
      .def_property_readonly("com_platform_m", &RobotModel::com_platform_m)
      .def_property_readonly("cable_density_kg_per_m", &RobotModel::cable_density_kg_per_m)
      .def_property_readonly("t_min_N", &RobotModel::t_min_N)
      .def_property_readonly("t_max_N", &RobotModel::t_max_N)
      .def_property_readonly("length_min_m", &RobotModel::length_min_m)
      .def_property_readonly("length_max_m", &RobotModel::length_max_m)
      .def_property_readonly("gravity_m_s2", &RobotModel::gravity_m_s2)
      .def("gravity_wrench", &RobotModel::gravity_wrench, py::arg("R") = Mat3::Identity(),
           "G = -[m g; c x m g] at orientation R")
      .def(
          "to_dict", [](const RobotModel& r) { return from_json(robot_to_json(r)); },
          "the robot as a robot file's JSON object")
      .def("__repr__", [](const RobotModel& r) {
        return "Robot(\"" + r.name() + "\", " + std::to_string(r.num_cables()) + " cables)";
      });
  m.def(
      "default_robot", [] { return std::make_shared<RobotModel>(default_robot_params()); },
      "the robot of docs/MODEL.md §Default robot (robots/kntu_cdrpm.json), built in code");
  m.def(
      "load_robot",
      [](const std::string& path) { return std::make_shared<RobotModel>(load_robot(path)); },
      py::arg("path"));
  m.def(
      "_robot_from_json",
      [](const py::object& d, const std::string& source) {
        return std::make_shared<RobotModel>(robot_from_json(to_json(d, source), source));
      },
      py::arg("robot"), py::arg("source"));

  py::class_<ControllerConfig>(m, "ControllerConfig",
                               "What a controller is built from (a scenario's \"controller\").")
      .def(py::init<>())
      .def_readwrite("type", &ControllerConfig::type)
      .def_readwrite("Kpw", &ControllerConfig::Kpw)
      .def_readwrite("Kvw", &ControllerConfig::Kvw)
      .def_readwrite("Kpj", &ControllerConfig::Kpj)
      .def_readwrite("Kvj", &ControllerConfig::Kvj)
      .def_readwrite("tension_distribution", &ControllerConfig::tension_distribution)
      .def_readwrite("joint_loop", &ControllerConfig::joint_loop)
      .def_readwrite("coriolis_feedforward", &ControllerConfig::coriolis_feedforward)
      .def_readwrite("gain_scale", &ControllerConfig::gain_scale)
      .def_property_readonly("tension_guard",
                             [](const ControllerConfig& c) { return to_string(c.guard); })
      .def(
          "validate",
          [](const ControllerConfig& c) {
            std::string why;
            if (!c.validate(&why)) throw ConfigError("controller: " + why);
          },
          "raises ConfigError naming the field if the configuration is unusable");

  py::class_<Reference>(m, "Reference", "Desired motion at one instant (world frame).")
      .def(py::init<>())
      .def_readwrite("pose", &Reference::pose)
      .def_readwrite("twist", &Reference::twist)
      .def_readwrite("accel", &Reference::accel)
      .def_readwrite("t_s", &Reference::t_s);

  py::class_<Trajectory, std::shared_ptr<Trajectory>>(m, "Trajectory")
      .def(
          "evaluate",
          [](const Trajectory& t, double t_s) {
            Reference r;
            t.evaluate(t_s, r);
            r.t_s = t_s;
            return r;
          },
          py::arg("t_s"))
      .def_property_readonly("duration_s", &Trajectory::duration_s)
      .def("__repr__", &Trajectory::describe);
  m.def(
      "_trajectory_from_json",
      [](const py::object& d, const std::string& source, const std::string& base_dir) {
        const nlohmann::json j = to_json(d, source);
        return std::shared_ptr<Trajectory>(trajectory_from_json(JsonView(j, source), base_dir));
      },
      py::arg("trajectory"), py::arg("source"), py::arg("base_dir"));

  py::class_<SimOptions>(m, "SimOptions", "A scenario's \"simulator\" options (part of them).")
      .def_readwrite("dt_s", &SimOptions::dt_s)
      .def_readwrite("t_end_s", &SimOptions::t_end_s)
      .def_readwrite("sampled", &SimOptions::sampled)
      .def_readwrite("rate_hz", &SimOptions::rate_hz)
      .def_readwrite("log_rate_hz", &SimOptions::log_rate_hz)
      .def_readwrite("progress", &SimOptions::progress)
      .def_readwrite("linear_analysis", &SimOptions::linear_analysis);

  py::class_<Scenario>(m, "Scenario", "A complete, validated simulation set-up.")
      .def_property_readonly("plant_robot",
                             [](const Scenario& s) { return unconst(s.plant_robot); })
      .def_property_readonly("controller_robot",
                             [](const Scenario& s) { return unconst(s.controller_robot); })
      .def_property_readonly("trajectory", [](const Scenario& s) { return unconst(s.trajectory); })
      .def_readwrite("controller", &Scenario::controller)
      .def_readwrite("sim", &Scenario::sim)
      .def("copy", [](const Scenario& s) { return Scenario(s); });
  m.def("load_scenario", &load_scenario, py::arg("path"));
  m.def(
      "_scenario_from_json",
      [](const py::object& d, const std::string& source, const std::string& base_dir) {
        return scenario_from_json(to_json(d, source), source, base_dir);
      },
      py::arg("scenario"), py::arg("source"), py::arg("base_dir"));
}

}  // namespace cdpr::python
