#include "cdpr/io/robot_json.hpp"

#include <cmath>
#include <optional>
#include <sstream>

#include "cdpr/io/json_view.hpp"

namespace cdpr {

namespace {

Mat3 read_inertia(const JsonView& v) {
  const auto& j = v.raw();
  if (j.is_number()) return v.as_number() * Mat3::Identity();
  if (j.is_array() && j.size() == 3 && j[0].is_number()) {
    Mat3 I = Mat3::Zero();
    for (int k = 0; k < 3; ++k) I(k, k) = v.at(static_cast<std::size_t>(k)).as_number();
    return I;
  }
  if (j.is_array() && j.size() == 3 && j[0].is_array()) {
    Mat3 I;
    for (int r = 0; r < 3; ++r) I.row(r) = v.at(static_cast<std::size_t>(r)).as_vec3().transpose();
    return I;
  }
  v.fail("expected a number (isotropic), 3 numbers (principal) or 3 rows of 3 numbers, got " +
         describe_json(j));
}

// "pulley": {"radius_m": r >= 0, "axis": [x, y, z] non-zero, default [0, 0, 1]}
// (docs/MODEL.md §Pulleys).
PulleyParams read_pulley(const JsonView& v) {
  v.require_object();
  v.only_keys({"radius_m", "axis"});
  PulleyParams q;
  q.radius_m = v.number("radius_m");
  if (q.radius_m < 0.0)
    v.fail_field("radius_m", "expected a radius >= 0 m, got " + v.at("radius_m").raw().dump());
  q.axis = v.vec3_or("axis", Vec3::UnitZ());
  // The norm by stableNorm: [1e308, 1e308, 0] has a norm of 1.4e308, not inf (RobotModel checks
  // the normalised direction).
  if (!(q.axis.stableNorm() > 1e-12) || !q.axis.allFinite())
    v.fail_field("axis", "expected a non-zero direction, got " + v.at("axis").raw().dump());
  return q;
}

// {"min": a, "max": b}, each optional.
void read_range(const JsonView& v, std::optional<double>& lo, std::optional<double>& hi) {
  v.require_object();
  v.only_keys({"min", "max"});
  if (v.has("min")) lo = v.number("min");
  if (v.has("max")) hi = v.number("max");
}

}  // namespace

void read_drive_fields(const JsonView& v, CableElasticity& e, WinchParams& w) {
  e.EA_N = v.number_or("cable_EA_N", e.EA_N);
  e.damping_N_s = v.number_or("cable_damping_N_s", e.damping_N_s);
  if (const std::string why = check_elasticity(e); !why.empty()) {
    const std::size_t colon = why.find(": ");
    v.fail_field(why.substr(0, colon), why.substr(colon + 2));
  }
  if (!v.has("winch")) return;
  const JsonView wv = v.at("winch");
  wv.require_object();
  wv.only_keys({"inertia_kg_m2", "gear_ratio", "drum_radius_m", "viscous_N_m_s", "coulomb_N_m",
                "torque_limit_N_m"});
  w.inertia_kg_m2 = wv.number_or("inertia_kg_m2", w.inertia_kg_m2);
  w.gear_ratio = wv.number_or("gear_ratio", w.gear_ratio);
  w.drum_radius_m = wv.number_or("drum_radius_m", w.drum_radius_m);
  w.viscous_N_m_s = wv.number_or("viscous_N_m_s", w.viscous_N_m_s);
  w.coulomb_N_m = wv.number_or("coulomb_N_m", w.coulomb_N_m);
  w.torque_limit_N_m = wv.number_or("torque_limit_N_m", w.torque_limit_N_m);
  if (const std::string why = check_winch(w); !why.empty()) {
    const std::size_t colon = why.find(": ");
    wv.fail_field(why.substr(6, colon - 6), why.substr(colon + 2));  // past "winch."
  }
}

namespace {

RobotModel read_robot(const nlohmann::json& j, const std::string& source) {
  const JsonView root(j, source);
  root.require_object();
  root.only_keys({"name", "source", "notes", "frame", "platform", "cable_density_kg_per_m",
                  "tension_N", "length_m", "cable_diameter_m", "gravity_m_s2", "cable_EA_N",
                  "cable_damping_N_s", "winch", "cables"});
  RobotParams p;
  p.name = root.string_or("name", "robot");
  p.source = root.string_or("source", "");
  if (root.has("notes")) {
    const JsonView notes = root.at("notes");
    notes.require_array();
    for (std::size_t i = 0; i < notes.size(); ++i) {
      const JsonView n = notes.at(i);
      if (!n.raw().is_string()) n.fail("expected a string, got " + describe_json(n.raw()));
      p.notes.push_back(n.raw().get<std::string>());
    }
  }

  const JsonView frame = root.at("frame");
  frame.only_keys({"half_length_m", "half_width_m", "half_height_m"});
  p.frame_half_extent_m = Vec3(frame.positive("half_length_m"), frame.positive("half_width_m"),
                               frame.positive("half_height_m"));

  const JsonView plat = root.at("platform");
  plat.only_keys({"half_size_m", "mass_kg", "inertia_kg_m2", "com_m"});
  p.platform_half_size_m = plat.positive("half_size_m");
  p.mass_kg = plat.number("mass_kg");
  p.inertia_kg_m2 = read_inertia(plat.at("inertia_kg_m2"));
  p.com_platform_m = plat.vec3_or("com_m", Vec3::Zero());

  p.cable_density_kg_per_m = root.number("cable_density_kg_per_m");
  const JsonView ten = root.at("tension_N");
  ten.only_keys({"min", "max"});
  p.t_min_N = ten.number("min");
  p.t_max_N = ten.number("max");
  if (root.has("length_m")) {
    std::optional<double> lo, hi;
    read_range(root.at("length_m"), lo, hi);
    p.length_min_m = lo.value_or(p.length_min_m);
    p.length_max_m = hi.value_or(p.length_max_m);
  }
  p.cable_diameter_m = root.number_or("cable_diameter_m", p.cable_diameter_m);
  p.gravity_m_s2 = root.vec3_or("gravity_m_s2", Vec3(0.0, 0.0, -kGravity_m_s2));
  read_drive_fields(root, p.elasticity, p.winch);

  const JsonView cables = root.at("cables");
  cables.require_array();
  bool any_limits = false;
  for (std::size_t i = 0; i < cables.size(); ++i) {
    const JsonView c = cables.at(i);
    c.require_object();
    c.only_keys(
        {"frame_anchor_m", "platform_anchor_m", "pulley", "tension_N", "length_m", "diameter_m"});
    p.frame_anchors_m.push_back(c.vec3("frame_anchor_m"));
    p.platform_anchors_m.push_back(c.vec3("platform_anchor_m"));
    if (c.has("pulley")) {
      p.pulleys.resize(cables.size());
      p.pulleys[i] = read_pulley(c.at("pulley"));
    }
    CableLimits l;
    if (c.has("tension_N")) read_range(c.at("tension_N"), l.t_min_N, l.t_max_N);
    if (c.has("length_m")) read_range(c.at("length_m"), l.length_min_m, l.length_max_m);
    if (c.has("diameter_m")) l.diameter_m = c.number("diameter_m");
    any_limits =
        any_limits || l.t_min_N || l.t_max_N || l.length_min_m || l.length_max_m || l.diameter_m;
    p.cable_limits.push_back(l);
  }
  if (!any_limits) p.cable_limits.clear();
  return RobotModel(std::move(p), source);
}

}  // namespace

RobotModel robot_from_json(const nlohmann::json& j, const std::string& source) {
  try {
    return read_robot(j, source);
  } catch (const ConfigError& e) {  // a cable's JSON path, with its number in words
    const std::string named = name_cables(e.what());
    if (named == e.what()) throw;
    throw ConfigError(named);
  }
}

RobotModel load_robot(const std::string& path) {
  return robot_from_json(read_json_file(path), path);
}

nlohmann::json robot_to_json(const RobotModel& robot) {
  const auto& p = robot.params();
  auto v3 = [](const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json j;
  j["name"] = p.name;
  if (!p.source.empty()) j["source"] = p.source;
  if (!p.notes.empty()) j["notes"] = p.notes;
  j["frame"] = {{"half_length_m", p.frame_half_extent_m.x()},
                {"half_width_m", p.frame_half_extent_m.y()},
                {"half_height_m", p.frame_half_extent_m.z()}};
  nlohmann::json inertia = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) inertia.push_back(v3(p.inertia_kg_m2.row(r).transpose()));
  j["platform"] = {{"half_size_m", p.platform_half_size_m},
                   {"mass_kg", p.mass_kg},
                   {"inertia_kg_m2", inertia},
                   {"com_m", v3(p.com_platform_m)}};
  j["cable_density_kg_per_m"] = p.cable_density_kg_per_m;
  j["tension_N"] = {{"min", p.t_min_N}, {"max", p.t_max_N}};
  // Only what differs from the built-in defaults, so that a robot file without the optional
  // fields round-trips to the same fields (and no infinity reaches JSON, which has none).
  const RobotParams def;
  nlohmann::json len = nlohmann::json::object();
  if (p.length_min_m != def.length_min_m) len["min"] = p.length_min_m;
  if (std::isfinite(p.length_max_m)) len["max"] = p.length_max_m;
  if (!len.empty()) j["length_m"] = len;
  if (p.cable_diameter_m != def.cable_diameter_m) j["cable_diameter_m"] = p.cable_diameter_m;
  j["gravity_m_s2"] = v3(p.gravity_m_s2);
  if (std::isfinite(p.elasticity.EA_N)) j["cable_EA_N"] = p.elasticity.EA_N;
  if (p.elasticity.damping_N_s != def.elasticity.damping_N_s)
    j["cable_damping_N_s"] = p.elasticity.damping_N_s;
  {
    const WinchParams& w = p.winch;
    const WinchParams& d = def.winch;
    nlohmann::json wj = nlohmann::json::object();
    if (w.inertia_kg_m2 != d.inertia_kg_m2) wj["inertia_kg_m2"] = w.inertia_kg_m2;
    if (w.gear_ratio != d.gear_ratio) wj["gear_ratio"] = w.gear_ratio;
    if (w.drum_radius_m != d.drum_radius_m) wj["drum_radius_m"] = w.drum_radius_m;
    if (w.viscous_N_m_s != d.viscous_N_m_s) wj["viscous_N_m_s"] = w.viscous_N_m_s;
    if (w.coulomb_N_m != d.coulomb_N_m) wj["coulomb_N_m"] = w.coulomb_N_m;
    if (std::isfinite(w.torque_limit_N_m)) wj["torque_limit_N_m"] = w.torque_limit_N_m;
    if (!wj.empty()) j["winch"] = wj;
  }
  j["cables"] = nlohmann::json::array();
  for (std::size_t i = 0; i < p.frame_anchors_m.size(); ++i) {
    nlohmann::json c = {{"frame_anchor_m", v3(p.frame_anchors_m[i])},
                        {"platform_anchor_m", v3(p.platform_anchors_m[i])}};
    if (i < p.pulleys.size() && p.pulleys[i])
      c["pulley"] = {{"radius_m", p.pulleys[i]->radius_m}, {"axis", v3(p.pulleys[i]->axis)}};
    if (i < p.cable_limits.size()) {
      const CableLimits& l = p.cable_limits[i];
      auto range = [&](const char* key, const std::optional<double>& lo,
                       const std::optional<double>& hi) {
        nlohmann::json r = nlohmann::json::object();
        if (lo) r["min"] = *lo;
        if (hi && std::isfinite(*hi)) r["max"] = *hi;
        if (!r.empty()) c[key] = r;
      };
      range("tension_N", l.t_min_N, l.t_max_N);
      range("length_m", l.length_min_m, l.length_max_m);
      if (l.diameter_m) c["diameter_m"] = *l.diameter_m;
    }
    j["cables"].push_back(c);
  }
  return j;
}

}  // namespace cdpr
