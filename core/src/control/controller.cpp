#include "cdpr/control/controller.hpp"

#include <cmath>

#include "cdpr/dynamics/dynamics.hpp"
#include "cdpr/model/so3.hpp"

namespace cdpr {

const char* to_string(ControllerType type) {
  switch (type) {
    case ControllerType::JointOnly:
      return "joint";
    case ControllerType::WorkspaceOnly:
      return "workspace";
    case ControllerType::IDC:
      return "idc";
    case ControllerType::Integrated:
      return "integrated";
  }
  return "?";
}

bool parse_controller_type(const std::string& name, ControllerType& out) {
  for (ControllerType t : {ControllerType::JointOnly, ControllerType::WorkspaceOnly,
                           ControllerType::IDC, ControllerType::Integrated})
    if (name == to_string(t)) {
      out = t;
      return true;
    }
  return false;
}

const char* to_string(TensionGuard guard) {
  return guard == TensionGuard::None ? "none" : "null_space_shift";
}

bool ControllerConfig::validate(std::string* why) const {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (!Kpw.allFinite() || (Kpw.array() < 0.0).any()) return fail("Kpw: expected finite gains >= 0");
  if (!Kvw.allFinite() || (Kvw.array() < 0.0).any()) return fail("Kvw: expected finite gains >= 0");
  if (!std::isfinite(Kpj) || Kpj < 0.0) return fail("Kpj: expected a finite gain >= 0");
  if (!std::isfinite(Kvj) || Kvj < 0.0) return fail("Kvj: expected a finite gain >= 0");
  if (td == TdMethod::Reference)
    return fail("tension_distribution: \"reference\" allocates and is for checks only");
  return true;
}

namespace {

Vec6 read_gain6(const JsonView& v, const std::string& key, const Vec6& fallback) {
  if (!v.has(key)) return fallback;
  const JsonView g = v.at(key);
  if (g.raw().is_number()) return Vec6::Constant(g.as_number());
  const auto n = v.numbers(key, 6);
  Vec6 out;
  for (int k = 0; k < 6; ++k) out[k] = n[static_cast<std::size_t>(k)];
  return out;
}

}  // namespace

ControllerConfig controller_config_from_json(const JsonView& v,
                                             const std::vector<std::string>& extra_keys) {
  v.require_object();
  std::vector<std::string> keys = {"type",          "Kpw",
                                   "Kvw",           "Kpj",
                                   "Kvj",           "tension_distribution",
                                   "tension_guard", "coriolis_feedforward"};
  keys.insert(keys.end(), extra_keys.begin(), extra_keys.end());
  v.only_keys(keys);
  ControllerConfig c;
  parse_controller_type(
      v.choice_or("type", {"joint", "workspace", "idc", "integrated"}, "integrated"), c.type);
  c.Kpw = read_gain6(v, "Kpw", c.Kpw);
  c.Kvw = read_gain6(v, "Kvw", c.Kvw);
  c.Kpj = v.number_or("Kpj", c.Kpj);
  c.Kvj = v.number_or("Kvj", c.Kvj);
  parse_td_method(
      v.choice_or("tension_distribution",
                  {"pseudo_inverse", "closed_form", "improved_closed_form", "exact", "active_set"},
                  "exact"),
      c.td);
  c.guard = v.choice_or("tension_guard", {"none", "null_space_shift"}, "none") == "none"
                ? TensionGuard::None
                : TensionGuard::NullSpaceShift;
  c.coriolis_feedforward = v.boolean_or("coriolis_feedforward", false);
  std::string why;
  if (!c.validate(&why)) v.fail(why);
  return c;
}

Controller::Controller(const RobotModel& model, const ControllerConfig& config)
    : model_(&model), config_(config), kin_d_(model), kin_x_(model) {
  out_.tensions_N.setZero(model.num_cables());
  out_.wrench_request.setZero();
}

const ControlOutput& Controller::compute(const Measurement& y, const Reference& ref) {
  const RobotModel& m = *model_;
  const double tmin = m.t_min_N(), tmax = m.t_max_N();
  const bool joint_loop =
      config_.type == ControllerType::JointOnly || config_.type == ControllerType::Integrated;
  const bool uses_pose = config_.type != ControllerType::JointOnly;
  out_.flags = 0;

  inverse_kinematics(m, ref.pose, kin_d_);
  // W at the measured pose for the pose-measuring controllers; the joint-only controller
  // measures no pose and distributes at the desired one.
  const KinematicsData* kin_w = &kin_d_;
  if (uses_pose) {
    inverse_kinematics(m, y.pose, kin_x_);
    kin_w = &kin_x_;
  }
  const Mat6M W = -kin_w->J.transpose();

  Vec6 F = m.gravity_wrench(uses_pose ? y.pose.R_world_platform : ref.pose.R_world_platform);
  if (uses_pose) {
    const Vec6 e = pose_error(ref.pose, y.pose);
    const Vec6 edot = ref.twist - y.twist;
    F += config_.Kpw.cwiseProduct(e) + config_.Kvw.cwiseProduct(edot);
  }
  if (config_.type == ControllerType::IDC || config_.type == ControllerType::Integrated) {
    // F_IDC = M^ xddot_d + G^ (paper eq. 13; eq. 18's M xdot_d is a typo, docs/MODEL.md
    // §Errata).
    const Mat3& R = y.pose.R_world_platform;
    F += platform_mass_matrix(m, R) * ref.accel;
    if (config_.coriolis_feedforward) {
      const Vec3 wd = ref.twist.tail<3>();
      const Mat3 Ic = R * m.inertia_kg_m2() * R.transpose();
      F.tail<3>() += wd.cross(Ic * wd);
    }
  }
  out_.wrench_request = F;
  out_.td = distribute_tensions(config_.td, W, F, tmin, tmax, out_.tensions_N);
  if (out_.td.status == TdStatus::Infeasible) out_.flags |= kTdInfeasible;
  if (out_.td.status == TdStatus::Degenerate || out_.td.status == TdStatus::InvalidInput)
    out_.flags |= kTdDegenerate;

  if (joint_loop) {
    // t_j = K_pj (L - L_d) + K_vj (Ldot - Ldot_d), L_d and Ldot_d = J(x_d) xdot_d from the
    // controller's model at the reference.
    const int n = m.num_cables();
    for (int i = 0; i < n; ++i) {
      const double Ldot_d = kin_d_.J.row(i).dot(ref.twist);
      out_.tensions_N[i] +=
          config_.Kpj * (y.L[i] - kin_d_.L[i]) + config_.Kvj * (y.Ldot[i] - Ldot_d);
    }
    if (config_.guard == TensionGuard::NullSpaceShift) {
      const TdResult g = guard_tensions(W, tmin, tmax, out_.tensions_N);
      if (!td_success(g.status)) out_.flags |= kGuardInfeasible;
    }
  }
  // 1 uN: below any physical meaning, above the solvers' rounding at the bounds.
  if (out_.tensions_N.minCoeff() < tmin - kTensionTolerance_N) out_.flags |= kBelowMin;
  if (out_.tensions_N.maxCoeff() > tmax + kTensionTolerance_N) out_.flags |= kAboveMax;
  return out_;
}

}  // namespace cdpr
