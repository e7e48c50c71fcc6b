#include "cdpr/model/robot_model.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <sstream>

#include "cdpr/io/json_view.hpp"

namespace cdpr {
namespace {

[[noreturn]] void bad(const std::string& source, const std::string& field, const std::string& msg) {
  throw ConfigError(source + ": " + field + ": " + msg);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

bool finite3(const Vec3& v) { return v.allFinite(); }

}  // namespace

RobotModel::RobotModel(RobotParams params, const std::string& source) : params_(std::move(params)) {
  const auto& p = params_;
  const std::size_t m = p.frame_anchors_m.size();
  if (p.platform_anchors_m.size() != m)
    bad(source, "cables", "frame and platform anchor counts differ");
  if (m < 7)
    bad(source, "cables",
        "expected at least 7 cables (6 DOF plus one for tension), got " + std::to_string(m));
  if (m > static_cast<std::size_t>(kMaxCables))
    bad(source, "cables",
        "expected at most " + std::to_string(kMaxCables) + " cables, got " + std::to_string(m));
  m_ = static_cast<int>(m);

  if (!std::isfinite(p.mass_kg)) bad(source, "platform.mass_kg", "expected a finite number");
  if (!(p.mass_kg > 0.0))
    bad(source, "platform.mass_kg", "expected a positive mass, got " + num(p.mass_kg));
  if (!p.inertia_kg_m2.allFinite())
    bad(source, "platform.inertia_kg_m2", "expected finite numbers");
  if ((p.inertia_kg_m2 - p.inertia_kg_m2.transpose()).cwiseAbs().maxCoeff() >
      1e-12 * p.inertia_kg_m2.cwiseAbs().maxCoeff())
    bad(source, "platform.inertia_kg_m2", "expected a symmetric matrix");
  {
    Eigen::SelfAdjointEigenSolver<Mat3> es(p.inertia_kg_m2);
    const Vec3 ev = es.eigenvalues();  // ascending
    if (!(ev[0] > 0.0))
      bad(source, "platform.inertia_kg_m2",
          "expected a positive definite matrix, smallest eigenvalue is " + num(ev[0]));
    // A rigid body's principal moments obey the triangle inequality I1 + I2 >= I3.
    if (ev[0] + ev[1] < ev[2] * (1.0 - 1e-9))
      bad(source, "platform.inertia_kg_m2",
          "principal moments " + num(ev[0]) + ", " + num(ev[1]) + ", " + num(ev[2]) +
              " violate the triangle inequality I1 + I2 >= I3 of a rigid body");
  }
  if (!finite3(p.com_platform_m)) bad(source, "platform.com_m", "expected finite numbers");
  if (!finite3(p.frame_half_extent_m) || !(p.frame_half_extent_m.minCoeff() > 0.0))
    bad(source, "frame", "expected positive finite half sizes");
  if (!std::isfinite(p.platform_half_size_m) || !(p.platform_half_size_m > 0.0))
    bad(source, "platform.half_size_m", "expected a positive number");
  if (!std::isfinite(p.cable_density_kg_per_m) || p.cable_density_kg_per_m < 0.0)
    bad(source, "cable_density_kg_per_m",
        "expected a finite number >= 0, got " + num(p.cable_density_kg_per_m));
  if (!std::isfinite(p.t_min_N)) bad(source, "tension_N.min", "expected a finite number");
  if (!std::isfinite(p.t_max_N)) bad(source, "tension_N.max", "expected a finite number");
  if (p.t_min_N < 0.0)
    bad(source, "tension_N.min", "expected a tension >= 0 N, got " + num(p.t_min_N));
  if (!(p.t_min_N < p.t_max_N))
    bad(source, "tension_N",
        "expected min < max, got min " + num(p.t_min_N) + " and max " + num(p.t_max_N));
  if (!finite3(p.gravity_m_s2)) bad(source, "gravity_m_s2", "expected finite numbers");

  a_.resize(3, m_);
  b_.resize(3, m_);
  for (int i = 0; i < m_; ++i) {
    const std::string where = "cables[" + std::to_string(i) + "]";
    if (!finite3(p.frame_anchors_m[i]))
      bad(source, where + ".frame_anchor_m", "expected finite numbers");
    if (!finite3(p.platform_anchors_m[i]))
      bad(source, where + ".platform_anchor_m", "expected finite numbers");
    a_.col(i) = p.frame_anchors_m[i];
    b_.col(i) = p.platform_anchors_m[i];
  }
  constexpr double kCoincident_m = 1e-9;
  for (int i = 0; i < m_; ++i) {
    for (int j = 0; j < i; ++j) {
      if ((a_.col(i) - a_.col(j)).norm() < kCoincident_m)
        bad(source, "cables[" + std::to_string(i) + "].frame_anchor_m",
            "coincides with cables[" + std::to_string(j) + "].frame_anchor_m");
      if ((b_.col(i) - b_.col(j)).norm() < kCoincident_m)
        bad(source, "cables[" + std::to_string(i) + "].platform_anchor_m",
            "coincides with cables[" + std::to_string(j) + "].platform_anchor_m");
    }
    if ((b_.col(i) - a_.col(i)).norm() < kCoincident_m)
      bad(source, "cables[" + std::to_string(i) + "]",
          "frame and platform anchors coincide at the home pose (zero cable length)");
  }

  // The Jacobian at the home pose (p = 0, R = I), paper eq. 5, must have rank 6, or the
  // cables cannot produce an arbitrary wrench anywhere near home.
  MatM6 J(m_, 6);
  for (int i = 0; i < m_; ++i) {
    const Vec3 l = b_.col(i) - a_.col(i);
    const Vec3 s = l.normalized();
    J.row(i).head<3>() = s.transpose();
    J.row(i).tail<3>() = b_.col(i).cross(s).transpose();
  }
  Eigen::JacobiSVD<MatM6> svd(J);
  const auto sv = svd.singularValues();
  if (!(sv[5] > 1e-9 * sv[0]))
    bad(source, "cables",
        "the layout's Jacobian is rank-deficient at the home pose (smallest singular value " +
            num(sv[5]) + ", largest " + num(sv[0]) + ")");
}

Vec6 RobotModel::gravity_wrench(const Mat3& R_world_platform) const {
  const Vec3 f = params_.mass_kg * params_.gravity_m_s2;  // weight, at the centre of mass
  const Vec3 c = R_world_platform * params_.com_platform_m;
  Vec6 G;
  G.head<3>() = -f;
  G.tail<3>() = -c.cross(f);
  return G;
}

RobotParams default_robot_params() {
  RobotParams p;
  p.name = "KNTU CDRPM (paper Table I, docs/MODEL.md layout)";
  for (int i = 0; i < 8; ++i) {
    const Vec3 sign((i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0);
    p.frame_anchors_m.push_back(sign.cwiseProduct(p.frame_half_extent_m));
    p.platform_anchors_m.push_back(p.platform_half_size_m * sign);
  }
  return p;
}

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
    c.only_keys({"frame_anchor_m", "platform_anchor_m"});
    p.frame_anchors_m.push_back(c.vec3("frame_anchor_m"));
    p.platform_anchors_m.push_back(c.vec3("platform_anchor_m"));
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
  for (std::size_t i = 0; i < p.frame_anchors_m.size(); ++i)
    j["cables"].push_back({{"frame_anchor_m", v3(p.frame_anchors_m[i])},
                           {"platform_anchor_m", v3(p.platform_anchors_m[i])}});
  return j;
}

}  // namespace cdpr
