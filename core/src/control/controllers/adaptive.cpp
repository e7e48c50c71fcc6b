// Adaptive inverse dynamics on the platform's mass and inertia, after Slotine and Li ("On the
// adaptive control of robot manipulators", IJRR 6(3), 1987), with parameter projection (Ioannou
// and Sun, "Robust Adaptive Control", 1996, §8.5). docs/MODEL.md §Controllers beyond the paper.
//
// Coordinates: nu = [v_C; w], the velocity of the centre of mass C (known offset r = R c) and the
// angular velocity, world frame. There the platform is  M_C nudot + C_C nu - m g = F_C, with
// M_C = diag(m I, I_w), I_w = R I_B R^T, and the Coriolis matrix
//   C_C w_r = (S(w) I_w - I_w S(w)) w_r / 2 - S(I_w w) w_r / 2,
// for which C_C w = w x I_w w and Mdot_C - 2 C_C = S(I_w w) is skew (the property the proof uses).
// With the workspace error e (pose_error) and Lambda = K_pw / K_vw per axis:
//   v_r = T (xdot_d + Lambda e),  s = nu - v_r = T (xdot - xdot_d - Lambda e),
//   T = [I, -S(r); 0, I] (the twist at G to nu), and vdot_r its exact derivative (edot of the
//   rotation through the inverse left Jacobian of SO(3)).
// Law:        F_C = Y(x, nu, v_r, vdot_r) theta^ - K_vw s,  F_G = [F; tau_C + r x F],
// Adaptation: theta^dot = -Gamma Y^T s, then projected on the box of parameter_bound_factor.
// Y theta = M_C vdot_r + C_C v_r - m g is linear in theta = [m, Ixx, Iyy, Izz, Ixy, Ixz, Iyz]
// (I_B about C in the platform frame): I_w a = R L(R^T a) theta_I.
// V = s^T M_C s / 2 + (theta^ - theta)^T Gamma^-1 (theta^ - theta) / 2 then has
// Vdot = -s^T K_vw s <= 0 when the cables deliver F_G (a feasible distribution) and nothing else
// acts. Projection on a box with a diagonal Gamma can only lower the second term when theta is in
// the box. theta^ is integrated with forward Euler over advance_clock()'s dt.
// Internal state: theta^ (7).
#include <algorithm>
#include <cmath>
#include <string>

#include "cdpr/control/controller.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/so3.hpp"

namespace cdpr {
namespace {

using Vec7 = Eigen::Matrix<double, 7, 1>;
using Mat67 = Eigen::Matrix<double, 6, 7>;
using Mat36 = Eigen::Matrix<double, 3, 6>;

// I_B b = L(b) [Ixx, Iyy, Izz, Ixy, Ixz, Iyz].
Mat36 inertia_regressor(const Vec3& b) {
  Mat36 L;
  L << b.x(), 0, 0, b.y(), b.z(), 0,  //
      0, b.y(), 0, b.x(), 0, b.z(),   //
      0, 0, b.z(), 0, b.x(), b.y();
  return L;
}

// J_l(phi)^-1: phidot = J_l^-1 w_e for R_e = exp(phi), Rdot_e = S(w_e) R_e.
Mat3 inverse_left_jacobian(const Vec3& phi) {
  const double a = phi.norm();
  const Mat3 S = skew(phi);
  if (a < 1e-6) return Mat3::Identity() - 0.5 * S + S * S / 12.0;
  const double c = 1.0 / (a * a) - (1.0 + std::cos(a)) / (2.0 * a * std::sin(a));
  return Mat3::Identity() - 0.5 * S + c * S * S;
}

class AdaptiveController final : public Controller {
 public:
  AdaptiveController(const RobotModel& m, const ControllerConfig& c) : Controller(m, c) {
    if (!(config_.Kvw.array() > 0.0).all())
      throw ConfigError(
          "controller: Kvw: the adaptive law needs damping > 0 on every axis "
          "(Lambda = K_pw / K_vw)");
    lambda_ = config_.Kpw.cwiseQuotient(config_.Kvw);
    const Mat3& I = m.inertia_kg_m2();
    theta0_ << m.mass_kg(), I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2);
    const double f = config_.options.number("parameter_bound_factor");
    lo_[0] = theta0_[0] / f;
    hi_[0] = theta0_[0] * f;
    const double Imax = std::max({I(0, 0), I(1, 1), I(2, 2)});
    for (int k = 1; k < 4; ++k) {
      lo_[k] = theta0_[k] / f;
      hi_[k] = theta0_[k] * f;
    }
    for (int k = 4; k < 7; ++k) {  // products of inertia: within +-(f - 1) of the largest moment
      lo_[k] = theta0_[k] - (f - 1.0) * Imax;
      hi_[k] = theta0_[k] + (f - 1.0) * Imax;
    }
    gamma_[0] = config_.options.number("adaptation_gain_mass");
    for (int k = 1; k < 7; ++k) gamma_[k] = config_.options.number("adaptation_gain_inertia");
    state_ = theta0_;
    rate_.setZero();
  }
  void reset() override {
    Controller::reset();
    state_ = theta0_;
    rate_.setZero();
  }
  // Loop states: none. The analysis holds the parameter estimates at theta0 (reset() before
  // each period it linearises leaves the adaptation rate 0): the adaptation is slow against the
  // loop's modes, and with it the frozen loop is the composite PD + feedforward of the law.
  StateInterface state_interface() const override { return StateInterface::Exposed; }
  const char* loop_state_assumption() const override {
    return "adaptive: parameter estimates frozen at the model's values";
  }
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    begin_step(y, ref, /*uses_pose=*/true);
    const double dt = advance_clock(ref);
    auto theta = state_.head<7>();
    if (dt > 0.0) theta = (theta + dt * rate_).cwiseMax(lo_).cwiseMin(hi_);

    const Mat3& R = y.pose.R_world_platform;
    const Vec3 r = R * model_->com_platform_m();
    const Vec3 w = y.twist.tail<3>();
    const Vec6 e = pose_error(ref.pose, y.pose);
    // edot exactly: the position part is v_d - v; R_e = R_d R^T turns at w_d - R_e w.
    Vec6 edot = ref.twist - y.twist;
    const Mat3 Re = ref.pose.R_world_platform * R.transpose();
    edot.tail<3>() = inverse_left_jacobian(e.tail<3>()) * (ref.twist.tail<3>() - Re * w);
    const Vec6 vr_G = ref.twist + lambda_.cwiseProduct(e);
    const Vec6 ar_G = ref.accel + lambda_.cwiseProduct(edot);
    const Vec6 s_G = y.twist - vr_G;
    // To C: T x = [x_lin - r x x_ang; x_ang]; Tdot x = [-(w x r) x x_ang; 0].
    auto to_C = [&](const Vec6& x) {
      Vec6 out = x;
      out.head<3>() -= r.cross(x.tail<3>());
      return out;
    };
    const Vec6 s = to_C(s_G);
    const Vec6 vr = to_C(vr_G);
    Vec6 ar = to_C(ar_G);
    ar.head<3>() -= w.cross(r).cross(vr_G.tail<3>());
    const Vec3 wr = vr.tail<3>(), awr = ar.tail<3>();

    Mat67 Y = Mat67::Zero();
    Y.block<3, 1>(0, 0) = ar.head<3>() - model_->gravity_m_s2();
    const Mat3 Rt = R.transpose();
    Y.block<3, 6>(3, 1) =
        R * inertia_regressor(Rt * awr) +
        0.5 * (skew(w) * R * inertia_regressor(Rt * wr) - R * inertia_regressor(Rt * w.cross(wr)) +
               skew(wr) * R * inertia_regressor(Rt * w));
    const Vec6 F_C = Y * theta - config_.Kvw.cwiseProduct(s);
    rate_ = -gamma_.cwiseProduct(Y.transpose() * s);

    Vec6 F;
    F.head<3>() = F_C.head<3>();
    F.tail<3>() = F_C.tail<3>() + r.cross(F_C.head<3>());
    distribute(F);
    if (config_.joint_loop) add_joint_pd(y, ref);
    return finish();
  }

 private:
  Vec6 lambda_;
  Vec7 theta0_, lo_, hi_, gamma_, rate_;
};

bool check_adaptive_options(const OptionValues& o, std::string* why) {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  for (const char* name : {"adaptation_gain_mass", "adaptation_gain_inertia"}) {
    const double g = o.number(name);
    if (!(g >= 0.0) || !std::isfinite(g))
      return fail(std::string(name) + ": expected a finite adaptation gain >= 0, got " +
                  format_shortest(g));
  }
  const double f = o.number("parameter_bound_factor");
  if (!(f > 1.0) || !std::isfinite(f))
    return fail("parameter_bound_factor: expected a finite factor > 1, got " + format_shortest(f));
  return true;
}

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::ControllerRegistry, registry) {
  cdpr::ControllerEntry e;
  e.name = "adaptive";
  e.description =
      "Slotine-Li adaptive inverse dynamics on mass and inertia: t = TD(Y theta^ - K_vw s), "
      "theta^dot = -Gamma Y^T s, projected";
  e.rank = 7;
  e.options = {{"adaptation_gain_mass", cdpr::OptionValue::of_number(20.0),
                "Gamma of the mass in theta^dot = -Gamma Y^T s, SI units (0: no adaptation)"},
               {"adaptation_gain_inertia", cdpr::OptionValue::of_number(2000.0),
                "Gamma of each inertia entry, SI units (0: no adaptation)"},
               {"parameter_bound_factor", cdpr::OptionValue::of_number(3.0),
                "projection: mass and moments of inertia within [1/f, f] times the model's, "
                "products within +-(f - 1) of the largest moment"}};
  e.make = &cdpr::make_controller_of<cdpr::AdaptiveController>;
  e.check_options = &cdpr::check_adaptive_options;
  registry.add(e);
}
