#include "cdpr/io/scenario_json.hpp"

#include <filesystem>
#include <random>

#include "cdpr/io/controller_json.hpp"
#include "cdpr/io/json_view.hpp"
#include "cdpr/io/options_json.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/io/trajectory_json.hpp"

namespace cdpr {
namespace {

std::string resolve(const std::string& base_dir, const std::string& p) {
  const std::filesystem::path path(p);
  if (path.is_absolute() || base_dir.empty()) return p;
  return (std::filesystem::path(base_dir) / path).string();
}

RobotModel robot_from_field(const JsonView& v, const std::string& base_dir) {
  if (v.raw().is_string()) {
    const std::string path = resolve(base_dir, v.raw().get<std::string>());
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
      v.fail(path + ": cannot open file (no such robot file; a relative path is from the " +
             "scenario's folder)");
    return load_robot(path);
  }
  if (v.raw().is_object()) return robot_from_json(v.raw(), v.file() + ": " + v.path());
  v.fail("expected a robot file name or a robot object, got " + describe_json(v.raw()));
}

std::uint64_t seed_of(const JsonView& v, const std::string& key, std::uint64_t fallback) {
  const long s = v.integer_or(key, static_cast<long>(fallback));
  if (s < 0) v.fail_field(key, "expected a seed >= 0");
  return static_cast<std::uint64_t>(s);
}

}  // namespace

RobotParams perturb_params(const RobotParams& truth, double mass_scale, double inertia_scale,
                           double density_scale, double anchor_error_m, std::uint64_t seed) {
  RobotParams p = truth;
  p.mass_kg *= mass_scale;
  p.inertia_kg_m2 *= inertia_scale;
  p.cable_density_kg_per_m *= density_scale;
  if (anchor_error_m > 0.0) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, anchor_error_m);
    for (auto& a : p.frame_anchors_m) a += Vec3(n(rng), n(rng), n(rng));
  }
  p.name += " (controller model)";
  return p;
}

namespace {

IdentifiedParamsReader& reader_slot() {
  static IdentifiedParamsReader reader = detail::builtin_identified_params_reader();
  return reader;
}

// controller.model: the controller's robot, the plant's unless a mismatch or estimates are given.
std::shared_ptr<const RobotModel> controller_robot_from(
    const JsonView& mv, const std::shared_ptr<const RobotModel>& plant_robot,
    const std::string& source, const std::string& base_dir) {
  mv.require_object();
  mv.only_keys({"robot", "mass_scale", "inertia_scale", "cable_density_scale", "anchor_error_m",
                "anchor_seed", "identified"});
  const RobotModel base =
      mv.has("robot") ? robot_from_field(mv.at("robot"), base_dir) : *plant_robot;
  const double ms = mv.number_or("mass_scale", 1.0), is = mv.number_or("inertia_scale", 1.0);
  const double ds = mv.number_or("cable_density_scale", 1.0);
  const double ae = mv.number_or("anchor_error_m", 0.0);
  // A model error is a factor of the truth; beyond 1e3 (or anchors off by more than a metre)
  // it is no longer an error model, and 1e300 overflowed the first command.
  if (!(ms > 0 && ms <= 1e3))
    mv.fail_field("mass_scale", "expected a scale in (0, 1000], got " + format_shortest(ms));
  if (!(is > 0 && is <= 1e3))
    mv.fail_field("inertia_scale", "expected a scale in (0, 1000], got " + format_shortest(is));
  if (!(ds >= 0 && ds <= 1e3))
    mv.fail_field("cable_density_scale",
                  "expected a scale in [0, 1000], got " + format_shortest(ds));
  if (!(ae >= 0 && ae <= 1.0))
    mv.fail_field("anchor_error_m",
                  "expected a standard deviation in [0, 1] m, got " + format_shortest(ae));
  if (mv.has("identified")) {
    // The plant's robot (or model.robot) with the estimates of `cdpr identify` substituted.
    const JsonView iv = mv.at("identified");
    if (!iv.raw().is_string())
      iv.fail("expected the path of an estimates JSON file, got " + describe_json(iv.raw()));
    const std::string est = resolve(base_dir, iv.raw().get<std::string>());
    const RobotParams ident = identified_params_reader()(base.params(), est);
    return std::make_shared<const RobotModel>(
        perturb_params(ident, ms, is, ds, ae, seed_of(mv, "anchor_seed", 1)),
        source + ": controller.model.identified");
  }
  if (ms == 1.0 && is == 1.0 && ds == 1.0 && ae == 0.0 && !mv.has("robot")) return plant_robot;
  return std::make_shared<const RobotModel>(
      perturb_params(base.params(), ms, is, ds, ae, seed_of(mv, "anchor_seed", 1)),
      source + ": controller.model");
}

void read_disturbance(const JsonView& dv, const std::string& base_dir, DisturbanceSpec& d) {
  dv.require_object();
  const DisturbanceRegistry& reg = disturbance_registry();
  if (dv.has("type")) {
    d.type = dv.string("type");
    if (!reg.find(d.type))
      dv.fail_field("type", "expected one of " + reg.choices() + ", got \"" + d.type + "\"");
  }
  d.options = read_options(dv, reg.schema_of(reg.at(d.type)), {"type"}, base_dir);
  with_option_errors(dv, [&] { return make_disturbance(d); });  // bad values fail here
}

// "plant": cable model, the true cables' density, the drive and the disturbance.
void read_plant(const JsonView& pv, const std::string& source, const std::string& base_dir,
                Scenario& sc) {
  pv.require_object();
  pv.only_keys({"cable_model", "slack_cables", "disturbance", "drive", "cable_density_kg_per_m",
                "cable_EA_N", "cable_damping_N_s", "winch", "inertia_feedforward",
                "coulomb_smoothing_m_s"});
  if (pv.has("cable_model")) {
    const std::string name = pv.string("cable_model");
    if (!parse_cable_model(name, sc.plant.cables))
      pv.fail_field("cable_model", "expected one of " + cable_model_registry().choices() +
                                       ", got \"" + name + "\"");
  }
  sc.plant.slack_cables = pv.boolean_or("slack_cables", true);
  // The true cables' mass per metre (their weight and inertia), which the controller's model
  // keeps from the robot file: a model error like any other.
  if (pv.has("cable_density_kg_per_m")) {
    RobotParams p = sc.plant_robot->params();
    p.cable_density_kg_per_m = pv.number("cable_density_kg_per_m");
    // 1e3 kg/m is a heavy chain's tenfold: above it the cables' weight swamps any platform.
    if (!(p.cable_density_kg_per_m >= 0.0 && p.cable_density_kg_per_m <= 1e3))
      pv.fail_field("cable_density_kg_per_m", "expected a mass per length in [0, 1000] kg/m, got " +
                                                  format_shortest(p.cable_density_kg_per_m));
    sc.plant_robot = std::make_shared<const RobotModel>(std::move(p), source + ": plant");
  }
  // The drive (docs/MODEL.md §Elastic cables and winches): the plant robot's stiffness and
  // winches, with the fields given here substituted.
  PlantOptions& pl = sc.plant;
  pl.drive = pv.choice_or("drive", {"ideal", "winch"}, "ideal") == "winch" ? DriveKind::Winch
                                                                           : DriveKind::Ideal;
  pl.drive_params_set = true;
  pl.elasticity = sc.plant_robot->params().elasticity;
  pl.winch = sc.plant_robot->params().winch;
  read_drive_fields(pv, pl.elasticity, pl.winch);
  pl.inertia_feedforward = pv.boolean_or("inertia_feedforward", true);
  pl.coulomb_smoothing_m_s = pv.number_or("coulomb_smoothing_m_s", pl.coulomb_smoothing_m_s);
  if (!(pl.coulomb_smoothing_m_s > 0.0))
    pv.fail_field("coulomb_smoothing_m_s",
                  "expected a speed > 0 m/s, got " + format_shortest(pl.coulomb_smoothing_m_s));
  try {
    resolve_drive_model(*sc.plant_robot, pl);
  } catch (const ConfigError& e) {
    const std::string what = e.what();  // "plant: <field>: <problem>"
    pv.fail(what.substr(what.find(": ") + 2));
  }
  if (pv.has("disturbance")) read_disturbance(pv.at("disturbance"), base_dir, pl.disturbance);
}

// "simulator.control": continuous or sampled control, the measurement and the estimator.
void read_control(const JsonView& c, SimOptions& o) {
  c.require_object();
  c.only_keys({"mode", "rate_hz", "noise_length_m", "noise_position_m", "noise_rotation_rad",
               "encoder_resolution_m", "delay_samples", "seed", "estimator",
               "velocity_bandwidth_hz", "velocity_damping"});
  // "rate_hz": "continuous" is continuous control, a mode and not a rate, so that a study
  // axis over rates can include it without a stand-in number.
  const bool rate_continuous = c.has("rate_hz") && c.at("rate_hz").raw().is_string();
  if (rate_continuous && c.string("rate_hz") != "continuous")
    c.fail_field("rate_hz",
                 "expected a rate in Hz or \"continuous\", got \"" + c.string("rate_hz") + "\"");
  const std::string mode =
      c.choice_or("mode", {"continuous", "sampled"}, rate_continuous ? "continuous" : "");
  if (rate_continuous && mode == "sampled")
    c.fail_field("rate_hz", "\"continuous\" contradicts \"mode\": \"sampled\"");
  // A rate without a mode means sampled control at that rate.
  o.sampled = mode == "sampled" || (mode.empty() && c.has("rate_hz"));
  if (!rate_continuous) o.rate_hz = c.number_or("rate_hz", o.rate_hz);
  const long delay = c.integer_or("delay_samples", 0);
  if (delay < 0 || delay > 100)
    c.fail_field("delay_samples", "expected an integer in 0..100, got " + std::to_string(delay));
  o.delay_samples = static_cast<int>(delay);
  o.noise_length_m = c.number_or("noise_length_m", 0.0);
  o.noise_position_m = c.number_or("noise_position_m", 0.0);
  o.noise_rotation_rad = c.number_or("noise_rotation_rad", 0.0);
  o.encoder_resolution_m = c.number_or("encoder_resolution_m", 0.0);
  o.seed = seed_of(c, "seed", 1);
  // The pose estimator (docs/MODEL.md §State estimation); SimOptions::validate (read_simulator)
  // checks the differentiator against the rate and the pose noise against the estimator.
  const std::string estimator =
      c.choice_or("estimator", {"true_pose", "forward_kinematics"}, "true_pose");
  o.estimator = estimator == "forward_kinematics" ? EstimatorKind::ForwardKinematics
                                                  : EstimatorKind::TruePose;
  o.velocity_bandwidth_hz = c.number_or("velocity_bandwidth_hz", o.velocity_bandwidth_hz);
  o.velocity_damping = c.number_or("velocity_damping", o.velocity_damping);
}

// "simulator": step, end, log rate, control, initial offset and divergence limits.
void read_simulator(const JsonView& sv, SimOptions& o) {
  sv.require_object();
  sv.only_keys({"dt_s", "t_end_s", "control", "initial_offset", "divergence", "log_rate_hz",
                "linear_analysis", "check_interference", "interference_cable_radius_m"});
  o.dt_s = sv.number_or("dt_s", o.dt_s);
  o.t_end_s = sv.number_or("t_end_s", o.t_end_s);
  // Absent means the trajectory's recommended end; a given value must be a duration.
  if (sv.has("t_end_s") && !(o.t_end_s > 0.0))
    sv.fail_field("t_end_s",
                  "expected a positive time (omit it for the trajectory's "
                  "recommended end), got " +
                      format_shortest(o.t_end_s));
  o.log_rate_hz = sv.number_or("log_rate_hz", o.log_rate_hz);
  // 0 means no log; a rate below one row per 1000 s is almost surely a typo.
  if (sv.has("log_rate_hz") && o.log_rate_hz != 0.0 && !(o.log_rate_hz >= 1e-3))
    sv.fail_field("log_rate_hz", "expected 0 (no log) or a rate >= 0.001 Hz, got " +
                                     format_shortest(o.log_rate_hz));
  o.linear_analysis = sv.boolean_or("linear_analysis", false);
  o.check_interference = sv.boolean_or("check_interference", false);
  o.interference_cable_radius_m =
      sv.number_or("interference_cable_radius_m", o.interference_cable_radius_m);
  if (sv.has("control")) read_control(sv.at("control"), o);
  if (sv.has("initial_offset")) {
    const JsonView c = sv.at("initial_offset");
    c.only_keys({"position_m", "rotation_rad"});
    o.offset_position_m = c.vec3_or("position_m", Vec3::Zero());
    o.offset_rotation_rad = c.vec3_or("rotation_rad", Vec3::Zero());
  }
  if (sv.has("divergence")) {
    const JsonView c = sv.at("divergence");
    c.only_keys({"position_m", "rotation_rad"});
    o.diverge_position_m = c.number_or("position_m", o.diverge_position_m);
    o.diverge_rotation_rad = c.number_or("rotation_rad", o.diverge_rotation_rad);
  }
  std::string why;
  if (!o.validate(&why)) sv.fail(why);
}

}  // namespace

const IdentifiedParamsReader& identified_params_reader() { return reader_slot(); }

void set_identified_params_reader(IdentifiedParamsReader reader) {
  reader_slot() = reader ? std::move(reader) : detail::builtin_identified_params_reader();
}

Scenario scenario_from_json(const nlohmann::json& j, const std::string& source,
                            const std::string& base_dir) {
  const JsonView root(j, source);
  root.require_object();
  root.only_keys(
      {"name", "description", "rules", "robot", "controller", "trajectory", "plant", "simulator"});
  Scenario sc;
  sc.plant_robot = std::make_shared<const RobotModel>(robot_from_field(root.at("robot"), base_dir));

  // Controller and its model.
  static const nlohmann::json kEmpty = nlohmann::json::object();
  const JsonView cv =
      root.has("controller") ? root.at("controller") : JsonView(kEmpty, source, "controller");
  sc.controller = controller_config_from_json(cv, {"model"});
  sc.controller_robot = controller_robot_from(
      cv.has("model") ? cv.at("model") : JsonView(kEmpty, source, "controller.model"),
      sc.plant_robot, source, base_dir);

  // Trajectory (default: the paper's helix).
  static const nlohmann::json kHelix = {{"type", "helix"}};
  sc.trajectory = trajectory_from_json(
      root.has("trajectory") ? root.at("trajectory") : JsonView(kHelix, source, "trajectory"),
      base_dir);

  if (root.has("plant")) read_plant(root.at("plant"), source, base_dir, sc);
  if (root.has("simulator")) read_simulator(root.at("simulator"), sc.sim);
  return sc;
}

Scenario load_scenario(const std::string& path) {
  const std::filesystem::path p(path);
  return scenario_from_json(read_json_file(path), path,
                            p.has_parent_path() ? p.parent_path().string() : std::string("."));
}

}  // namespace cdpr
