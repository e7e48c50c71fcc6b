// `cdpr identify`: fit the dynamic parameters or calibrate the kinematics from a log CSV, or
// generate an exciting trajectory. See core/include/cdpr/identification.hpp.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cdpr/ident/identification.hpp"
#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/json_view.hpp"
#include "cdpr/io/sim_output.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cli.hpp"

namespace cdpr::cli {
namespace {

void print_result(const IdResult& r, const char* what) {
  std::printf("%s: %s, %d samples, %d iterations, %.3f s, rank %d/%d, condition %.3g\n", what,
              r.success ? "ok" : "FAILED", r.num_samples, r.iterations, r.time_s,
              r.identifiability.rank, r.identifiability.num_parameters,
              r.identifiability.condition_number);
  for (const auto& e : r.estimates)
    std::printf("  %-24s %14.8g +- %-12.4g%s\n", e.name.c_str(), e.value, e.sigma,
                e.identifiable ? "" : "  UNIDENTIFIABLE");
  if (!r.identifiability.unidentifiable.empty()) {
    std::printf("  unidentifiable:");
    for (const auto& n : r.identifiability.unidentifiable) std::printf(" %s", n.c_str());
    std::printf("\n");
  }
  std::printf("  reduced chi2 %.4g (%s), outliers %d\n", r.reduced_chi2,
              r.sigma_from_residuals ? "sigma scaled by it" : "given sigma", r.num_outliers);
}

int run_identify(const Args& args) {
  if (!args.has("robot"))
    throw std::runtime_error("cdpr identify: --robot ROBOT.json is required (see --help)");
  const RobotModel robot = load_robot(args.get("robot"));
  const long threads = args.get_long("threads");
  if (threads < 1) throw std::runtime_error("--threads: expected at least 1");
  RobustLoss loss;
  if (!parse_robust_loss(args.get("loss"), loss))
    throw std::runtime_error("--loss: expected none, huber or cauchy, got \"" + args.get("loss") +
                             "\"");
  CableOptions cables;
  if (!parse_cable_model(args.get("cable-model"), cables))
    throw std::runtime_error(
        "--cable-model: expected massless, inertial, inertial_with_weight or weight_only, got \"" +
        args.get("cable-model") + "\"");

  if (args.has("excite")) {
    if (!args.positional().empty())
      throw std::runtime_error("cdpr identify --excite: no log file expected");
    ExcitationOptions eo;
    eo.duration_s = args.get_double("duration");
    eo.seed = static_cast<unsigned long>(args.get_long("seed"));
    eo.base_frequency_hz = args.get_double("base-frequency");
    eo.harmonics = static_cast<int>(args.get_long("harmonics"));
    DynIdOptions io;
    io.cables = cables;
    io.fit_bias = args.flag("bias");
    const Excitation ex = make_excitation(robot, eo, io);
    write_trajectory_csv(*ex.trajectory, args.get_double("rate"), args.get("excite"));
    std::printf(
        "wrote %s: multi-sine excitation, %.1f s, amplitude scale %.3f, condition number of the "
        "dynamic identification %.4g (rank %d/%d)\n",
        args.get("excite").c_str(), eo.duration_s, ex.amplitude_scale, ex.condition_number,
        ex.identifiability.rank, ex.identifiability.num_parameters);
    return 0;
  }

  if (args.positional().size() != 1)
    throw std::runtime_error("cdpr identify: expected one log CSV file (see --help)");
  const std::string log_path = args.positional()[0];
  const std::string fit = args.get("fit");
  if (fit != "dynamics" && fit != "calibration" && fit != "offsets" && fit != "all")
    throw std::runtime_error("--fit: expected dynamics, calibration, offsets or all, got \"" + fit +
                             "\"");
  const bool dyn = fit == "dynamics" || fit == "all";
  const bool kin = fit != "dynamics";
  const IdentificationLog log = read_identification_log(log_path, robot.num_cables(), dyn, kin,
                                                        static_cast<int>(args.get_long("window")));
  const long stride = args.get_long("stride");
  if (stride < 1) throw std::runtime_error("--stride: expected at least 1");

  nlohmann::json out = {{"log", log_path},
                        {"robot", args.get("robot")},
                        {"cable_model", to_string(cables)},
                        {"loss", to_string(loss)}};
  if (dyn) {
    DynIdOptions o;
    o.cables = cables;
    o.fit_bias = args.flag("bias");
    o.fit_density = !args.flag("no-density");
    o.loss = loss;
    o.loss_scale = args.get_double("loss-scale");
    o.tension_sigma_N = args.get_double("tension-sigma");
    o.num_threads = static_cast<int>(threads);
    std::vector<DynSample> s;
    for (std::size_t k = 0; k < log.dynamics.size(); k += static_cast<std::size_t>(stride))
      s.push_back(log.dynamics[k]);
    const IdResult r = identify_dynamics(robot, s, o);
    print_result(r, "dynamics");
    out["dynamics"] = result_to_json(r, "dynamics");
    out["dynamics"]["derivatives"] = log.had_derivatives ? "from the log" : "differentiated";
  }
  if (kin) {
    KinCalOptions o;
    o.mode = fit == "offsets" ? KinCalMode::OffsetsOnly : KinCalMode::MeasuredPoses;
    o.fit_frame_anchors = fit != "offsets";
    o.fit_platform_anchors = args.flag("platform-anchors");
    o.fit_offsets = args.flag("offsets") || fit == "offsets";
    o.loss = loss;
    o.loss_scale = args.get_double("loss-scale");
    o.length_sigma_m = args.get_double("length-sigma");
    o.num_threads = static_cast<int>(threads);
    std::vector<KinSample> s;
    for (std::size_t k = 0; k < log.kinematics.size(); k += static_cast<std::size_t>(stride))
      s.push_back(log.kinematics[k]);
    const IdResult r = calibrate_kinematics(robot, s, o);
    print_result(r, "kinematics");
    out["kinematics"] = result_to_json(r, "kinematics");
  }
  const std::string path = args.get("out");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  write_file_atomic(path, out.dump(2) + "\n");
  std::printf("wrote %s\n", path.c_str());
  return 0;
}

const CommandRegistrar reg(
    {"identify",
     "fit dynamic parameters / calibrate anchors from a log, or make an excitation",
     "cdpr identify LOG.csv --robot ROBOT.json [--fit dynamics|calibration|offsets|all] "
     "[options]\n       cdpr identify --excite OUT.csv --robot ROBOT.json [--duration S]",
     "LOG.csv: the simulator's log.csv (cdpr simulate) or a user's log with the columns\n"
     "  t_s, x_m, y_m, z_m, qw, qx, qy, qz                pose (world frame, quaternion w first)\n"
     "  t1_N .. tm_N                                      tensions (--fit dynamics)\n"
     "  L1_m .. Lm_m                                      measured lengths (calibration)\n"
     "  vx_m_s.. wz_rad_s, ax_m_s2.. alphaz_rad_s2        optional twist / acceleration\n"
     "(all columns documented in core/include/cdpr/identification.hpp). Without derivative\n"
     "columns the poses are differentiated by a local quadratic fit over +-WINDOW rows.\n"
     "--fit dynamics: mass, centre of mass, inertia tensor (SPD), cable density [, bias].\n"
     "--fit calibration: frame anchors (and --platform-anchors, --offsets) from the lengths at\n"
     "  the logged (measured) poses. --fit offsets: encoder zero-length offsets with unknown\n"
     "  poses. --fit all: dynamics and calibration.\n"
     "ROBOT.json is the nominal model: the starting point, and the anchors and gravity of the\n"
     "dynamic fit. Writes OUT (JSON): estimates with 1-sigma, identifiability (rank, condition\n"
     "number, unidentifiable parameters by name), residual RMS, and a \"model\" object usable\n"
     "as {\"controller\": {\"model\": {\"identified\": OUT}}} in a scenario.\n"
     "--excite OUT.csv: writes a feasible multi-sine trajectory CSV (trajectory.hpp format, for\n"
     "{\"type\": \"csv\"}) and prints the condition number of the identification it gives.\n"
     "Exit status: 0 ok, 1 bad input.",
     {{"robot", "ROBOT.json", "nominal robot (required)", ""},
      {"fit", "WHAT", "dynamics | calibration | offsets | all", "dynamics"},
      {"cable-model", "NAME", "cable physics of the fitted model", "inertial"},
      {"bias", "", "also fit a constant wrench bias", ""},
      {"no-density", "", "keep the cable density at the nominal value", ""},
      {"platform-anchors", "", "calibration: also fit the platform anchors b_i", ""},
      {"offsets", "", "calibration: also fit encoder length offsets", ""},
      {"loss", "NAME", "none | huber | cauchy", "none"},
      {"loss-scale", "K", "robust loss scale, in residual sigmas", "3"},
      {"tension-sigma", "N", "tension noise sigma (0: estimate from residuals)", "0"},
      {"length-sigma", "M", "length noise sigma (0: estimate from residuals)", "0"},
      {"window", "ROWS", "differentiation half window", "2"},
      {"stride", "ROWS", "use every ROWS-th sample", "1"},
      {"threads", "N", "Ceres threads", "1"},
      {"out", "FILE", "output JSON", "results/identification/estimates.json"},
      {"excite", "OUT.csv", "write an excitation trajectory instead of fitting", ""},
      {"duration", "S", "excitation duration", "12"},
      {"base-frequency", "HZ", "excitation base frequency", "0.25"},
      {"harmonics", "K", "excitation harmonics per DOF", "4"},
      {"seed", "N", "excitation phase seed", "1"},
      {"rate", "HZ", "excitation CSV sample rate", "1000"}},
     run_identify});

}  // namespace
}  // namespace cdpr::cli
