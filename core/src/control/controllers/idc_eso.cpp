// IDC plus an extended-state disturbance observer on the platform momentum (docs/MODEL.md
// §Controllers beyond the paper):
//   t = TD(K_pw e + K_vw edot + M^ xddot_d + G^ - d^).
//
// Why the momentum: at the centre of mass C, with p = [m v_C; I_C w] in the world frame,
// Newton-Euler is exactly  pdot = u + d,  u = the cables' wrench plus the weight about C, d the
// disturbance about C (Euler's d(I_C w)/dt = torque holds in the world frame, no gyroscopic
// term). So an observer of (p, d) needs no Coriolis term and no acceleration:
//   p^dot = u + d^ + l1 (p - p^),    d^dot = l2 (p - p^)
// (Han's extended-state observer of order 2 per axis, the disturbance the extended state; the
// momentum form of Ohishi's and De Luca's disturbance observers). For a constant d the error
// obeys s^2 + l1 s + l2 = 0: l1 = 2 w_o, l2 = w_o^2 puts both poles at -w_o.
// Discrete (advance_clock()'s dt = T, u held over the period as the ZOH command is):
//   e_{k+1} = [1 - T l1, T; -T l2, 1] e_k,
// stable iff both roots of z^2 - (2 - T l1) z + (1 - T l1 + T^2 l2) are inside the unit circle;
// with l1 = 2 w_o, l2 = w_o^2 that is a double root at 1 - w_o T, so w_o < 2/T (check_period).
// u uses the last command clipped at 0 (a cable cannot push) at the measured pose. Everything
// the model does not know (cable inertia, a mass error) is part of d^: the observer also
// compensates model errors, at its bandwidth.
// Internal state: p^ (6, about C) then d^ as a wrench at the platform origin G (6).
#include <cmath>
#include <complex>
#include <string>

#include "cdpr/control/controller.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/so3.hpp"

namespace cdpr {
namespace {

struct ObserverGains {
  double l1 = 0, l2 = 0;
};

ObserverGains observer_gains(const OptionValues& o) {
  ObserverGains g{o.number("observer_l1"), o.number("observer_l2")};
  if (g.l1 == 0.0 && g.l2 == 0.0) {
    const double w = 2.0 * M_PI * o.number("observer_bandwidth_hz");
    g = {2.0 * w, w * w};
  }
  return g;
}

// The largest |root| of z^2 + a1 z + a0.
double largest_root(double a1, double a0) {
  const std::complex<double> d = std::sqrt(std::complex<double>(a1 * a1 - 4.0 * a0, 0.0));
  return std::max(std::abs((-a1 + d) / 2.0), std::abs((-a1 - d) / 2.0));
}

std::string gains_name(const OptionValues& o) {
  return o.number("observer_l1") == 0.0 && o.number("observer_l2") == 0.0
             ? "observer_bandwidth_hz: " + format_shortest(o.number("observer_bandwidth_hz")) +
                   " Hz"
             : "observer_l1, observer_l2: " + format_shortest(o.number("observer_l1")) + ", " +
                   format_shortest(o.number("observer_l2"));
}

bool check_eso_options(const OptionValues& o, std::string* why) {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  const double f = o.number("observer_bandwidth_hz");
  if (!(f > 0.0) || !std::isfinite(f))
    return fail("observer_bandwidth_hz: expected a bandwidth > 0 Hz, got " + format_shortest(f));
  const double l1 = o.number("observer_l1"), l2 = o.number("observer_l2");
  if (!std::isfinite(l1) || !std::isfinite(l2))
    return fail("observer_l1, observer_l2: expected finite gains");
  if (l1 == 0.0 && l2 == 0.0) return true;
  // s^2 + l1 s + l2 is Hurwitz iff l1 > 0 and l2 > 0.
  if (!(l1 > 0.0 && l2 > 0.0)) {
    const std::complex<double> d = std::sqrt(std::complex<double>(l1 * l1 - 4.0 * l2, 0.0));
    const std::complex<double> s1 = (-l1 + d) / 2.0, s2 = (-l1 - d) / 2.0;
    return fail(
        "observer_l1, observer_l2: " + format_shortest(l1) + ", " + format_shortest(l2) +
        " put an observer pole at Re s = " + format_shortest(std::max(s1.real(), s2.real())) +
        " 1/s: expected both > 0 (poles in the left half plane), or both 0 to use "
        "observer_bandwidth_hz");
  }
  return true;
}

class IdcEsoController final : public Controller {
 public:
  IdcEsoController(const RobotModel& m, const ControllerConfig& c)
      : Controller(m, c), gains_(observer_gains(config_.options)) {
    state_.setZero(12);
  }
  void reset() override {
    Controller::reset();
    state_.setZero();
    started_ = false;
  }
  // Loop states: p^, d^ about C, the last innovation and the last known wrench about C (24).
  // state_'s d^ about G is recomputed from them at the next call.
  StateInterface state_interface() const override { return StateInterface::Exposed; }
  int loop_state_size() const override { return 24; }
  void save_loop_state(double* out) const override {
    Vec6::Map(out) = state_.head<6>();
    Vec6::Map(out + 6) = d_c_;
    Vec6::Map(out + 12) = innovation_;
    Vec6::Map(out + 18) = u_c_;
  }
  void load_loop_state(const double* in) override {
    state_.head<6>() = Eigen::Map<const Vec6>(in);
    d_c_ = Eigen::Map<const Vec6>(in + 6);
    innovation_ = Eigen::Map<const Vec6>(in + 12);
    u_c_ = Eigen::Map<const Vec6>(in + 18);
    started_ = true;
  }
  bool check_period(double T, std::string* why) const override {
    const double rho =
        largest_root(-(2.0 - T * gains_.l1), 1.0 - T * gains_.l1 + T * T * gains_.l2);
    if (rho < 1.0) return true;
    if (why)
      *why = gains_name(config_.options) + " at a controller period of " + format_shortest(T) +
             " s puts the discrete observer's poles at |z| = " + format_shortest(rho) +
             ": expected < 1 (with a bandwidth, below 1/(pi T) = " +
             format_shortest(1.0 / (M_PI * T)) + " Hz)";
    return false;
  }
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    begin_step(y, ref, /*uses_pose=*/true);
    const double dt = advance_clock(ref);
    const Mat3& R = y.pose.R_world_platform;
    const Vec3 r = R * model_->com_platform_m();
    const Mat3 Ic = R * model_->inertia_kg_m2() * R.transpose();
    const Vec3 w = y.twist.tail<3>();
    Vec6 p;
    p.head<3>() = model_->mass_kg() * (y.twist.head<3>() + w.cross(r));
    p.tail<3>() = Ic * w;
    auto p_hat = state_.head<6>();
    if (!started_) {
      p_hat = p;
      d_c_.setZero();
      innovation_.setZero();
      u_c_.setZero();
      started_ = true;
    } else if (dt > 0.0) {
      p_hat += dt * (u_c_ + d_c_ + gains_.l1 * innovation_);
      d_c_ += dt * gains_.l2 * innovation_;
    }
    innovation_ = p - p_hat;
    // d^ about C as a wrench at G: the same force, the moment moved by r x f.
    Vec6 d_G;
    d_G.head<3>() = d_c_.head<3>();
    d_G.tail<3>() = d_c_.tail<3>() + r.cross(d_c_.head<3>());
    state_.tail<6>() = d_G;

    const Vec6 G = gravity_wrench(y, ref, true);
    Vec6 F = G;
    add_workspace_pd(y, ref, F);
    add_idc_feedforward(y, ref, F);
    F -= d_G;
    distribute(F);
    if (config_.joint_loop) add_joint_pd(y, ref);
    // The known wrench of the next period about C: cables (as commanded, none pushing) plus the
    // weight, -G^.
    const Vec6 u_G = W_ * out_.tensions_N.cwiseMax(0.0) - G;
    u_c_.head<3>() = u_G.head<3>();
    u_c_.tail<3>() = u_G.tail<3>() - r.cross(u_G.head<3>());
    return finish();
  }

 private:
  ObserverGains gains_;
  Vec6 d_c_ = Vec6::Zero();         ///< d^ about C
  Vec6 innovation_ = Vec6::Zero();  ///< p - p^ at the last call
  Vec6 u_c_ = Vec6::Zero();         ///< the known wrench about C of the last command
  bool started_ = false;
};

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::ControllerRegistry, registry) {
  cdpr::ControllerEntry e;
  e.name = "idc_eso";
  e.description =
      "IDC plus a momentum extended-state observer: t = TD(K_pw e + K_vw edot + M^ xddot_d + G^ "
      "- d^)";
  e.rank = 6;
  e.options = {{"observer_bandwidth_hz", cdpr::OptionValue::of_number(20.0),
                "observer bandwidth f_o: both poles at -2 pi f_o (l1 = 2 w_o, l2 = w_o^2)"},
               {"observer_l1", cdpr::OptionValue::of_number(0.0),
                "explicit observer gain l1, 1/s (with observer_l2; both 0: from the bandwidth)"},
               {"observer_l2", cdpr::OptionValue::of_number(0.0),
                "explicit observer gain l2, 1/s^2 (with observer_l1)"}};
  e.make = &cdpr::make_controller_of<cdpr::IdcEsoController>;
  e.check_options = &cdpr::check_eso_options;
  registry.add(e);
}
