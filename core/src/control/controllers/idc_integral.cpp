// IDC with integral action (computed torque PID; Craig, "Introduction to Robotics", ch. 10):
//   t = TD(K_pw e + K_vw edot + K_iw z + M^ xddot_d + G^),   zdot = e,
// so that a constant disturbance wrench leaves no steady error: at rest the PD terms vanish and
// K_iw z balances it. z is integrated with forward Euler over advance_clock()'s dt. Anti-windup:
// z is frozen while the last distribution was infeasible (the cables could not deliver more), and
// |K_iw z| is clamped per axis to integral_limit.
//
// Stability per axis (model exact, at rest): m s^3 + K_v s^2 + K_p s + K_i is Hurwitz iff
// K_i < K_p K_v / m (Routh); the constructor refuses a larger K_iw with the bound in the message.
// gain_scale multiplies K_iw by its square, so that the Routh margin K_i m / (K_p K_v) of the
// configured gains is kept when "auto" scales K_pw and K_vw down for a slow control rate.
// Internal state: z (6).
#include <algorithm>
#include <cmath>
#include <string>

#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/dynamics.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/so3.hpp"

namespace cdpr {
namespace {

class IdcIntegralController final : public Controller {
 public:
  IdcIntegralController(const RobotModel& m, const ControllerConfig& c)
      : Controller(m, c),
        Kiw_(config_.options.vec6("Kiw") * (config_.gain_scale * config_.gain_scale)),
        limit_(config_.options.vec6("integral_limit")) {
    // The axis masses of the model at the home orientation: platform_mass_matrix's diagonal.
    const Mat6 M = platform_mass_matrix(m, Mat3::Identity());
    for (int a = 0; a < 6; ++a) {
      const double bound = config_.Kpw[a] * config_.Kvw[a] / M(a, a);
      if (Kiw_[a] >= bound)
        throw ConfigError(
            "controller: Kiw: axis " + std::to_string(a) + " gain " + format_shortest(Kiw_[a]) +
            " makes the PID loop unstable: expected < K_pw K_vw / m = " + format_shortest(bound) +
            " (Routh)");
    }
    state_.setZero(6);
  }
  void reset() override {
    Controller::reset();
    state_.setZero();
    frozen_ = false;
  }
  // Loop states: z (6). The anti-windup freeze and clamp are taken as inactive (their switching
  // is no part of a linearisation); the analysis flags an infeasible distribution.
  StateInterface state_interface() const override { return StateInterface::Exposed; }
  int loop_state_size() const override { return 6; }
  void save_loop_state(double* out) const override { Vec6::Map(out) = state_.head<6>(); }
  void load_loop_state(const double* in) override {
    state_.head<6>() = Eigen::Map<const Vec6>(in);
    frozen_ = false;
  }
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    begin_step(y, ref, /*uses_pose=*/true);
    const double dt = advance_clock(ref);
    const Vec6 e = pose_error(ref.pose, y.pose);
    if (dt > 0.0 && !frozen_) {
      for (int a = 0; a < 6; ++a) {
        const double z = state_[a] + dt * e[a];
        // The clamp is on the wrench K_i z; an axis without integral gain keeps z = 0.
        state_[a] = Kiw_[a] > 0.0 ? std::clamp(z, -limit_[a] / Kiw_[a], limit_[a] / Kiw_[a]) : 0.0;
      }
    }
    Vec6 F = gravity_wrench(y, ref, true);
    add_workspace_pd(e, ref.twist - y.twist, F);
    add_idc_feedforward(y, ref, F);
    F += Kiw_.cwiseProduct(state_.head<6>());
    distribute(F);
    frozen_ = (out_.flags & kTdInfeasible) != 0;
    if (config_.joint_loop) add_joint_pd(y, ref);
    return finish();
  }

 private:
  Vec6 Kiw_;
  Vec6 limit_;
  bool frozen_ = false;
};

bool check_integral_options(const OptionValues& o, std::string* why) {
  const Vec6 k = o.vec6("Kiw"), lim = o.vec6("integral_limit");
  if (!k.allFinite() || (k.array() < 0.0).any()) {
    if (why) *why = "Kiw: expected finite integral gains >= 0";
    return false;
  }
  if (!(lim.array() > 0.0).all()) {
    if (why) *why = "integral_limit: expected limits > 0 (N, N m; inf for none)";
    return false;
  }
  return true;
}

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::ControllerRegistry, registry) {
  cdpr::ControllerEntry e;
  e.name = "idc_integral";
  e.description =
      "IDC with integral action: t = TD(K_pw e + K_vw edot + K_iw int e + M^ xddot_d + G^)";
  e.rank = 5;
  e.options = {{"Kiw", cdpr::OptionValue::of_vec6(cdpr::Vec6::Constant(1e5)),
                "integral gain K_iw (diagonal), N/(m s) and N m/(rad s)"},
               {"integral_limit", cdpr::OptionValue::of_vec6(cdpr::Vec6::Constant(100.0)),
                "anti-windup: the largest |K_iw int e| per axis, N and N m"}};
  e.make = &cdpr::make_controller_of<cdpr::IdcIntegralController>;
  e.check_options = &cdpr::check_integral_options;
  registry.add(e);
}
