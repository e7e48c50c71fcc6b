// Identification: the dynamic fit, the kinematic calibration, synthetic samples and the log
// reader (the fitting functions of cdpr/ident/identification.hpp). The fits release the GIL.
#include "cdpr/ident/identification.hpp"
#include "cdpr/io/ident_csv.hpp"
#include "cdpr/io/ident_json.hpp"
#include "common.hpp"

namespace cdpr::python {

namespace {

RobustLoss loss_of(const std::string& name) {
  RobustLoss l = RobustLoss::None;
  if (!parse_robust_loss(name, l))
    throw std::invalid_argument("loss: expected \"none\", \"huber\" or \"cauchy\", got \"" + name +
                                "\"");
  return l;
}

}  // namespace

void bind_ident(py::module_& m) {
  py::class_<DynSample>(m, "DynSample", "One dynamic sample: pose, twist, acceleration, tensions.")
      .def(py::init<>())
      .def_readwrite("t_s", &DynSample::t_s)
      .def_readwrite("pose", &DynSample::pose)
      .def_readwrite("twist", &DynSample::twist)
      .def_readwrite("accel", &DynSample::accel)
      .def_property(
          "tensions_N", [](const DynSample& s) { return Eigen::VectorXd(s.tensions_N); },
          [](DynSample& s, const Eigen::VectorXd& t) { s.tensions_N = to_vecm(t, "tensions_N"); });
  py::class_<KinSample>(m, "KinSample", "One kinematic sample: pose and measured lengths.")
      .def(py::init<>())
      .def_readwrite("t_s", &KinSample::t_s)
      .def_readwrite("pose", &KinSample::pose)
      .def_property(
          "L_m", [](const KinSample& s) { return Eigen::VectorXd(s.L_m); },
          [](KinSample& s, const Eigen::VectorXd& L) { s.L_m = to_vecm(L, "L_m"); });

  py::class_<IdResult>(m, "IdResult", "A fit's estimates and its honest status.")
      .def_readonly("success", &IdResult::success)
      .def_readonly("failure_reason", &IdResult::failure_reason)
      .def_readonly("message", &IdResult::message)
      .def_property_readonly(
          "estimates",
          [](const IdResult& r) {
            py::dict d;
            for (const Estimate& e : r.estimates)
              d[py::str(e.name)] = py::make_tuple(e.value, e.sigma);
            return d;
          },
          "name -> (value, sigma)")
      .def_property_readonly("unidentifiable",
                             [](const IdResult& r) { return r.identifiability.unidentifiable; })
      .def_property_readonly("condition_number",
                             [](const IdResult& r) { return r.identifiability.condition_number; })
      .def_readonly("reduced_chi2", &IdResult::reduced_chi2)
      .def_readonly("relative_residual", &IdResult::relative_residual)
      .def_readonly("num_samples", &IdResult::num_samples)
      .def_readonly("residual_rms", &IdResult::residual_rms)
      .def_readonly("bias", &IdResult::bias)
      .def(
          "robot",
          [](const IdResult& r) { return std::make_shared<RobotModel>(r.params, "identified"); },
          "the nominal robot with the estimates substituted (ConfigError if not a valid robot)")
      .def(
          "to_dict",
          [](const IdResult& r, const std::string& kind) {
            return from_json(result_to_json(r, kind));
          },
          py::arg("kind") = "dynamics", "the JSON of `cdpr identify`");

  py::class_<IdentificationLog>(m, "IdentificationLog")
      .def_readonly("dynamics", &IdentificationLog::dynamics)
      .def_readonly("kinematics", &IdentificationLog::kinematics)
      .def_readonly("excluded_slack", &IdentificationLog::excluded_slack)
      .def_readonly("excluded_saturated", &IdentificationLog::excluded_saturated);
  m.def(
      "read_identification_log",
      [](const std::string& path, int num_cables, bool need_dynamics, bool need_kinematics,
         int half_window) {
        return read_identification_log(path, num_cables, need_dynamics, need_kinematics,
                                       half_window);
      },
      py::arg("path"), py::arg("num_cables"), py::arg("dynamics") = true,
      py::arg("kinematics") = false, py::arg("half_window") = 2);

  m.def(
      "synthesize_dynamics",
      [](const RobotModel& truth, const Trajectory& traj, double rate_hz, bool cable_inertia,
         bool cable_weight) {
        if (!(rate_hz > 0.0)) throw std::invalid_argument("rate_hz: expected a number > 0");
        CableOptions c;
        c.inertia = cable_inertia;
        c.weight = cable_weight;
        return synthesize_dynamics(truth, c, traj, rate_hz);
      },
      py::arg("robot"), py::arg("trajectory"), py::arg("rate_hz"), py::arg("cable_inertia") = true,
      py::arg("cable_weight") = false, "exactly consistent samples along a trajectory");
  m.def(
      "identify_dynamics",
      [](const RobotModel& nominal, const std::vector<DynSample>& samples, bool fit_com,
         bool fit_inertia, bool fit_density, bool fit_bias, const std::string& loss,
         double tension_sigma_N, bool cable_inertia, bool cable_weight, int max_iterations) {
        DynIdOptions o;
        o.fit_com = fit_com;
        o.fit_inertia = fit_inertia;
        o.fit_density = fit_density;
        o.fit_bias = fit_bias;
        o.loss = loss_of(loss);
        o.tension_sigma_N = tension_sigma_N;
        o.cables.inertia = cable_inertia;
        o.cables.weight = cable_weight;
        o.max_iterations = max_iterations;
        py::gil_scoped_release nogil;
        return identify_dynamics(nominal, samples, o);
      },
      py::arg("robot"), py::arg("samples"), py::arg("fit_com") = true,
      py::arg("fit_inertia") = true, py::arg("fit_density") = true, py::arg("fit_bias") = false,
      py::arg("loss") = "none", py::arg("tension_sigma_N") = 0.0, py::arg("cable_inertia") = true,
      py::arg("cable_weight") = false, py::arg("max_iterations") = 100);
  m.def(
      "calibrate_kinematics",
      [](const RobotModel& nominal, const std::vector<KinSample>& samples, const std::string& mode,
         bool fit_frame_anchors, bool fit_platform_anchors, bool fit_offsets,
         const std::string& loss, double length_sigma_m, int max_iterations) {
        KinCalOptions o;
        if (mode == "measured_poses")
          o.mode = KinCalMode::MeasuredPoses;
        else if (mode == "offsets_only")
          o.mode = KinCalMode::OffsetsOnly;
        else
          throw std::invalid_argument(
              "mode: expected \"measured_poses\" or \"offsets_only\", got \"" + mode + "\"");
        o.fit_frame_anchors = fit_frame_anchors;
        o.fit_platform_anchors = fit_platform_anchors;
        o.fit_offsets = fit_offsets;
        o.loss = loss_of(loss);
        o.length_sigma_m = length_sigma_m;
        o.max_iterations = max_iterations;
        py::gil_scoped_release nogil;
        return calibrate_kinematics(nominal, samples, o);
      },
      py::arg("robot"), py::arg("samples"), py::arg("mode") = "measured_poses",
      py::arg("fit_frame_anchors") = true, py::arg("fit_platform_anchors") = false,
      py::arg("fit_offsets") = false, py::arg("loss") = "none", py::arg("length_sigma_m") = 0.0,
      py::arg("max_iterations") = 100);
}

}  // namespace cdpr::python
