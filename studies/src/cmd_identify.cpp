// `cdpr identify`: fit the dynamic parameters or calibrate the kinematics from a log CSV, or
// generate an exciting trajectory. See core/include/cdpr/ident/identification.hpp.
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cdpr/ident/identification.hpp"
#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/ident_csv.hpp"
#include "cdpr/io/ident_json.hpp"
#include "cdpr/io/input_limits.hpp"
#include "cdpr/io/json_view.hpp"
#include "cdpr/io/progress.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/io/sim_output.hpp"
#include "cdpr/model/errors.hpp"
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
  if (!r.success) std::printf("  FAILED: %s\n", r.failure_reason.c_str());
  if (r.excluded_slack + r.excluded_saturated > 0)
    std::printf("  samples with slack / saturated cables: %d / %d (excluded unless --keep-slack)\n",
                r.excluded_slack, r.excluded_saturated);
  if (!r.solver_log.empty())
    std::printf("  Ceres logged %zu messages (solver_log in the output); first: %.200s\n",
                r.solver_log.size(), r.solver_log.front().c_str());
  for (const auto& e : r.estimates)
    std::printf("  %-24s %14.8g +- %-12.4g%s\n", e.name.c_str(), e.value, e.sigma,
                e.identifiable ? "" : "  UNIDENTIFIABLE");
  if (!r.identifiability.unidentifiable.empty()) {
    std::printf("  unidentifiable:");
    for (const auto& n : r.identifiability.unidentifiable) std::printf(" %s", n.c_str());
    std::printf("\n");
  }
  std::printf("  reduced chi2 %.4g (%s), outliers %d", r.reduced_chi2,
              r.sigma_from_residuals ? "sigma scaled by it" : "given sigma", r.num_outliers);
  if (r.relative_residual > 0.0)
    std::printf(", residual %.3g %% of the measured wrench", 100.0 * r.relative_residual);
  std::printf("\n");
}

struct IdentifyArgs {
  std::vector<std::string> logs;  ///< one, or none with --excite
  std::string robot, fit = "dynamics", cable_model = "inertial", loss = "none";
  std::string out = "results/identification/estimates.json", excite;
  bool bias = false, no_density = false, platform_anchors = false, offsets = false;
  bool keep_slack = false, quiet = false;
  double loss_scale = 3, tension_sigma = 0, length_sigma = 0;
  int window = 2, stride = 1, threads = 1;
  double duration = 12, base_frequency = 0.25, rate = 1000;
  int harmonics = 4;
  long seed = 1;
};

int run_identify(const IdentifyArgs& a) {
  const RobotModel robot = load_robot(a.robot);
  // The validators accepted the names, so these parses succeed.
  RobustLoss loss;
  parse_robust_loss(a.loss, loss);
  CableOptions cables;
  parse_cable_model(a.cable_model, cables);

  if (!a.excite.empty()) {
    if (!a.logs.empty()) throw UsageError("--excite: no log file expected");
    // The CSV has duration x rate rows: refuse a file of more than 1e8 rows before the work.
    if (a.duration * a.rate > 1e8)
      throw UsageError("--duration " + format_shortest(a.duration) + " s at --rate " +
                       format_shortest(a.rate) + " Hz is more than 1e8 CSV rows");
    prepare_output("--excite", a.excite, OutputKind::File);
    ExcitationOptions eo;
    eo.duration_s = a.duration;
    eo.seed = static_cast<unsigned long>(a.seed);
    eo.base_frequency_hz = a.base_frequency;
    eo.harmonics = a.harmonics;
    DynIdOptions io;
    io.cables = cables;
    io.fit_bias = a.bias;
    const Excitation ex = make_excitation(robot, eo, io);
    write_trajectory_csv(*ex.trajectory, a.rate, a.excite);
    std::printf(
        "wrote %s: multi-sine excitation, %.1f s, amplitude scale %.3f, condition number of the "
        "dynamic identification %.4g (rank %d/%d)\n",
        a.excite.c_str(), eo.duration_s, ex.amplitude_scale, ex.condition_number,
        ex.identifiability.rank, ex.identifiability.num_parameters);
    return 0;
  }

  if (a.logs.size() != 1) throw UsageError("expected one log CSV file");
  // Before the log is read and fitted: an unwritable --out is refused in milliseconds.
  prepare_output("--out", a.out, OutputKind::File);
  const std::string& log_path = a.logs[0];
  const bool dyn = a.fit == "dynamics" || a.fit == "all";
  const bool kin = a.fit != "dynamics";
  const IdentificationLog log = read_identification_log(log_path, robot.num_cables(), dyn, kin,
                                                        a.window, &robot.t_max_N(), !a.keep_slack);
  const auto stride = static_cast<std::size_t>(a.stride);

  nlohmann::json out = {{"log", log_path},
                        {"robot", a.robot},
                        {"fit", a.fit},
                        {"cable_model", to_string(cables)},
                        {"loss", to_string(loss)}};
  DynIdOptions dopt;
  dopt.cables = cables;
  dopt.fit_bias = a.bias;
  dopt.fit_density = !a.no_density;
  dopt.loss = loss;
  dopt.loss_scale = a.loss_scale;
  dopt.tension_sigma_N = a.tension_sigma;
  dopt.num_threads = a.threads;
  KinCalOptions kopt;
  kopt.mode = a.fit == "offsets" ? KinCalMode::OffsetsOnly : KinCalMode::MeasuredPoses;
  kopt.fit_frame_anchors = a.fit != "offsets";
  kopt.fit_platform_anchors = a.platform_anchors;
  kopt.fit_offsets = a.offsets || a.fit == "offsets";
  kopt.loss = loss;
  kopt.loss_scale = a.loss_scale;
  kopt.length_sigma_m = a.length_sigma;
  kopt.num_threads = a.threads;
  std::vector<DynSample> ds;
  for (std::size_t k = 0; k < log.dynamics.size(); k += stride) ds.push_back(log.dynamics[k]);
  std::vector<KinSample> ks;
  for (std::size_t k = 0; k < log.kinematics.size(); k += stride) ks.push_back(log.kinematics[k]);
  auto dynamics_json = [&](IdResult& r) {
    r.excluded_slack = log.excluded_slack;
    r.excluded_saturated = log.excluded_saturated;
    print_result(r, "dynamics");
    out["dynamics"] = result_to_json(r, "dynamics");
    out["dynamics"]["derivatives"] = log.had_derivatives ? "from the log" : "differentiated";
    out["dynamics"]["tensions"] = log.applied_tensions ? "applied (ta<i>_N)" : "logged (t<i>_N)";
  };
  bool ok = true;
  std::string reason;
  // The fit and the calibration show their solver's iterations on stderr (--quiet: not).
  const auto with_progress = [&](const char* label, const auto& work) {
    Progress bar(label);
    const ProgressScope scope(a.quiet ? nullptr : &bar);
    auto result = work();
    if (!a.quiet) bar.finish();
    return result;
  };
  if (dyn && ds.empty()) {
    ok = false;
    reason = "no dynamic sample left: " + std::to_string(log.excluded_slack) + " with slack and " +
             std::to_string(log.excluded_saturated) + " with saturated cables excluded";
  } else if (a.fit == "all") {
    ChainResult c = with_progress("identify calibration, then fit",
                                  [&] { return identify_chain(robot, ks, ds, kopt, dopt); });
    print_result(c.kinematics, "kinematics");
    out["kinematics"] = result_to_json(c.kinematics, "kinematics");
    if (c.kinematics.success) dynamics_json(c.dynamics);
    ok = c.success;
    reason = c.failure_reason;
  } else if (dyn) {
    IdResult r = with_progress("identify fit", [&] { return identify_dynamics(robot, ds, dopt); });
    dynamics_json(r);
    ok = r.success;
    reason = r.failure_reason;
    // A dynamic fit trusts ROBOT.json's anchors; the log's cable lengths, when it has them, show
    // whether that geometry is the robot's (judged like a calibration's residual).
    if (ok && !log.kinematics.empty()) {
      const double rms = geometry_residual_rms_m(robot, log.kinematics);
      const double limit =
          a.length_sigma > 0 ? 3.0 * a.length_sigma : KinCalOptions{}.max_residual_rms_m;
      out["dynamics"]["geometry_check"] = {{"length_residual_rms_m", rms}, {"limit_m", limit}};
      std::printf(
          "geometry check: logged lengths against ROBOT.json's inverse kinematics, %.3g m RMS "
          "(limit %.3g m)\n",
          rms, limit);
      if (!(rms <= limit)) {
        ok = false;
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "the log's cable lengths disagree with ROBOT.json's geometry by %.3g m RMS "
                      "(limit %.3g m): the anchors are off, so the dynamic fit is biased; "
                      "calibrate first (--fit all)",
                      rms, limit);
        reason = buf;
      }
    }
  } else {
    const IdResult r = with_progress("identify calibration",
                                     [&] { return calibrate_kinematics(robot, ks, kopt); });
    print_result(r, "kinematics");
    out["kinematics"] = result_to_json(r, "kinematics");
    ok = r.success;
    reason = r.failure_reason;
  }
  out["success"] = ok;
  out["failure_reason"] = reason;
  const std::filesystem::path parent = std::filesystem::path(a.out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  write_file_atomic(a.out, out.dump(2) + "\n");
  std::printf("wrote %s%s\n", a.out.c_str(), ok ? "" : " (marked \"success\": false)");
  if (!ok) {
    std::fprintf(stderr, "cdpr identify: the fit failed: %s\n", reason.c_str());
    return 3;
  }
  return 0;
}

Action configure(CLI::App& app) {
  auto a = std::make_shared<IdentifyArgs>();
  app.add_option("LOG.csv", a->logs, "log to fit (not with --excite)")
      ->expected(0, 1)
      ->check(CLI::ExistingFile);
  app.add_option("--robot", a->robot, "nominal robot")
      ->required()
      ->type_name("ROBOT.json")
      ->check(CLI::ExistingFile);
  app.add_option("--fit", a->fit, "dynamics | calibration | offsets | all")
      ->type_name("WHAT")
      ->check(one_of({"dynamics", "calibration", "offsets", "all"}));
  app.add_option("--cable-model", a->cable_model, "cable physics of the fitted model")
      ->type_name("NAME")
      ->check(one_of(cable_model_registry().names()));
  app.add_flag("--bias", a->bias, "also fit a constant wrench bias");
  app.add_flag("--keep-slack", a->keep_slack,
               "fit the samples with slack or saturated cables too (diagnosis: with commanded "
               "tensions the residual check then typically fails)");
  app.add_flag("--no-density", a->no_density, "keep the cable density at the nominal value");
  app.add_flag("--platform-anchors", a->platform_anchors,
               "calibration: also fit the platform anchors b_i");
  app.add_flag("--offsets", a->offsets, "calibration: also fit encoder length offsets");
  app.add_flag("--quiet", a->quiet, "no progress on stderr");
  app.add_option("--loss", a->loss, "none | huber | cauchy")
      ->type_name("NAME")
      ->check(parsed_by(parse_robust_loss, "none, huber or cauchy"));
  app.add_option("--loss-scale", a->loss_scale, "robust loss scale, in residual sigmas")
      ->type_name("K")
      ->check(number(Bound::Positive));
  app.add_option("--tension-sigma", a->tension_sigma,
                 "tension noise sigma (0: estimate from residuals)")
      ->type_name("N")
      ->check(number(Bound::NonNegative));
  app.add_option("--length-sigma", a->length_sigma,
                 "length noise sigma (0: estimate from residuals)")
      ->type_name("M")
      ->check(number(Bound::NonNegative));
  app.add_option("--window", a->window, "differentiation half window")
      ->type_name("ROWS")
      ->check(integer(1, 100000));
  app.add_option("--stride", a->stride, "use every ROWS-th sample")
      ->type_name("ROWS")
      ->check(integer(1));
  app.add_option("--threads", a->threads, "Ceres threads")->type_name("N")->check(integer(1, 4096));
  app.add_option("--out", a->out, "output JSON")->type_name("FILE");
  app.add_option("--excite", a->excite, "write an excitation trajectory instead of fitting")
      ->type_name("OUT.csv");
  app.add_option("--duration", a->duration, "excitation duration")
      ->type_name("S")
      ->check(number(Bound::Positive));
  app.add_option("--base-frequency", a->base_frequency, "excitation base frequency")
      ->type_name("HZ")
      ->check(number(Bound::Positive));
  app.add_option("--harmonics", a->harmonics, "excitation harmonics per DOF")
      ->type_name("K")
      ->check(integer(1, 1000));
  app.add_option("--seed", a->seed, "excitation phase seed")
      ->type_name("N")
      ->check(integer(0, LONG_MAX));
  app.add_option("--rate", a->rate, "excitation CSV sample rate")
      ->type_name("HZ")
      ->check(number(Bound::Positive));
  return [a] { return run_identify(*a); };
}

const CommandRegistrar reg(
    {"identify", "fit dynamic parameters / calibrate anchors from a log, or make an excitation",
     "cdpr identify LOG.csv --robot ROBOT.json [--fit dynamics|calibration|offsets|all] "
     "[options]\n       cdpr identify --excite OUT.csv --robot ROBOT.json [--duration S]",
     "LOG.csv: the simulator's log.csv (cdpr simulate) or a user's log with the columns\n"
     "  t_s, x_m, y_m, z_m, qw, qx, qy, qz                pose (world frame, quaternion w first)\n"
     "  t1_N .. tm_N                                      tensions (--fit dynamics)\n"
     "  L1_m .. Lm_m                                      measured lengths (calibration)\n"
     "  vx_m_s.. wz_rad_s, ax_m_s2.. alphaz_rad_s2        optional twist / acceleration\n"
     "  ta1_N .. tam_N, clipped                           applied tensions, slack flag\n"
     "(all columns documented in core/include/cdpr/ident/identification.hpp). Without\n"
     "derivative columns the poses are differentiated by a local quadratic fit over +-WINDOW\n"
     "rows. The fit uses the applied tensions when the log has them, and drops (and counts)\n"
     "samples with a slack (<= 0 N, clipped) or saturated (> t_max) cable in their window.\n"
     "--fit dynamics: mass, centre of mass, inertia tensor (SPD), cable density [, bias].\n"
     "--fit calibration: frame anchors (and --platform-anchors, --offsets) from the lengths at\n"
     "  the logged (measured) poses. --fit offsets: encoder zero-length offsets with unknown\n"
     "  poses. --fit all: the chain: calibration first, then the dynamics with the\n"
     "  calibrated anchors.\n"
     "ROBOT.json is the nominal model: the starting point, and the anchors and gravity of the\n"
     "dynamic fit. Writes OUT (JSON): estimates with 1-sigma, identifiability (rank, condition\n"
     "number, unidentifiable parameters by name), residual RMS, and a \"model\" object usable\n"
     "as {\"controller\": {\"model\": {\"identified\": OUT}}} in a scenario.\n"
     "--excite OUT.csv: writes a feasible multi-sine trajectory CSV (trajectory.hpp format, for\n"
     "{\"type\": \"csv\"}) and prints the condition number of the identification it gives.\n"
     "A fit that fails a check (Ceres failure, non-finite residual or Jacobian, rank below the\n"
     "parameter count, failed covariance, residuals far above the noise: identification.hpp,\n"
     "\"Honest status\") is written with \"success\": false and a \"failure_reason\", which a\n"
     "scenario refuses. Ceres' messages go to \"solver_log\" in OUT, not to stderr.\n"
     "Exit status: 0 ok, 3 the fit failed (OUT written), 2 bad command line, 1 bad input.",
     configure});

}  // namespace
}  // namespace cdpr::cli
