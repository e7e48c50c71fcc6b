#include "cdpr/io/robot_json.hpp"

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
  if (!(q.axis.norm() > 1e-12))
    v.fail_field("axis", "expected a non-zero direction, got " + v.at("axis").raw().dump());
  return q;
}

}  // namespace

RobotModel robot_from_json(const nlohmann::json& j, const std::string& source) {
  const JsonView root(j, source);
  root.require_object();
  root.only_keys({"name", "frame", "platform", "cable_density_kg_per_m", "tension_N",
                  "gravity_m_s2", "cables"});
  RobotParams p;
  p.name = root.string_or("name", "robot");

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
  p.gravity_m_s2 = root.vec3_or("gravity_m_s2", Vec3(0.0, 0.0, -kGravity_m_s2));

  const JsonView cables = root.at("cables");
  cables.require_array();
  for (std::size_t i = 0; i < cables.size(); ++i) {
    const JsonView c = cables.at(i);
    c.require_object();
    c.only_keys({"frame_anchor_m", "platform_anchor_m", "pulley"});
    p.frame_anchors_m.push_back(c.vec3("frame_anchor_m"));
    p.platform_anchors_m.push_back(c.vec3("platform_anchor_m"));
    if (c.has("pulley")) {
      p.pulleys.resize(cables.size());
      p.pulleys[i] = read_pulley(c.at("pulley"));
    }
  }
  return RobotModel(std::move(p), source);
}

RobotModel load_robot(const std::string& path) {
  return robot_from_json(read_json_file(path), path);
}

nlohmann::json robot_to_json(const RobotModel& robot) {
  const auto& p = robot.params();
  auto v3 = [](const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json j;
  j["name"] = p.name;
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
  j["gravity_m_s2"] = v3(p.gravity_m_s2);
  j["cables"] = nlohmann::json::array();
  for (std::size_t i = 0; i < p.frame_anchors_m.size(); ++i) {
    nlohmann::json c = {{"frame_anchor_m", v3(p.frame_anchors_m[i])},
                        {"platform_anchor_m", v3(p.platform_anchors_m[i])}};
    if (i < p.pulleys.size() && p.pulleys[i])
      c["pulley"] = {{"radius_m", p.pulleys[i]->radius_m}, {"axis", v3(p.pulleys[i]->axis)}};
    j["cables"].push_back(std::move(c));
  }
  return j;
}

}  // namespace cdpr
