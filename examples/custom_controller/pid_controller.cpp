// Workspace PID: t = TD(K_pw e + K_vw edot + K_iw ∫e dt + G^), the library's workspace PD plus
// integral action, composed from the building blocks of cdpr::Controller.
//
// Written outside the library, against the installed public headers only (<cdpr/...>), and
// registered at run time with cdpr::controller_registry().add(). The built-in idc_integral
// (core/src/control/controllers/idc_integral.cpp) follows the same contract but is compiled into
// the library and registered by CDPR_REGISTER_BUILTIN; this file shows that a program linking
// the installed cdpr::core needs nothing more than the public Controller API to do the same.
//
// Why: under a constant disturbance wrench d the PD settles where K_pw e = -d (the steady-state
// error |e| = |d| / K_pw per axis); the integral keeps growing while e != 0, so at rest it
// supplies -d and e -> 0.
//
// The contract of cdpr::Controller (core/include/cdpr/control/controller.hpp), as a stateful
// law keeps it:
//  - the integral is a state outside the plant's RK4 state, and compute() runs at every RK4 stage
//    (continuous control) or once per sample (sampled control): the step comes from
//    advance_clock(), which is 0 unless the reference time ref.t_s moved forward. The integral
//    uses the rectangle rule with the error of the latest call at the previous time,
//      I += e_prev dt,
//    so stages at the same time only replace e_prev; under sampled control this is forward
//    Euler over the sample period, exact for the zero-order hold;
//  - the integral is the law's internal_state() (6: ∫e dt, m s and rad s);
//  - reset() clears it and calls Controller::reset(), which restarts advance_clock()'s clock
//    (and clears the tension distribution's workspace) for the next run;
//  - the options are checked by the registry entry's check_options, which
//    ControllerConfig::validate runs, so a scenario file's bad value is reported with the file's
//    name and the option's path before any controller is built; the constructor only reads them.
// Anti-windup: each component of K_iw I is clipped to ±integral_limit (N, N m).
#include "pid_controller.hpp"

#include <cdpr/control/controller.hpp>
#include <cdpr/model/so3.hpp>
#include <string>

namespace example {
namespace {

class PidController final : public cdpr::Controller {
 public:
  PidController(const cdpr::RobotModel& m, const cdpr::ControllerConfig& c)
      : Controller(m, c),
        Kiw_(config_.options.vec6("Kiw")),
        limit_(config_.options.number("integral_limit")) {
    state_.setZero(6);  // internal_state(): ∫e dt
  }

  const cdpr::ControlOutput& compute(const cdpr::Measurement& y,
                                     const cdpr::Reference& ref) override {
    begin_step(y, ref, /*uses_pose=*/true);
    const double dt = advance_clock(ref);
    const cdpr::Vec6 e = cdpr::pose_error(ref.pose, y.pose);
    if (dt > 0.0) state_.head<6>() += e_prev_ * dt;
    e_prev_ = e;

    cdpr::Vec6 F = gravity_wrench(y, ref, true);
    add_workspace_pd(e, ref.twist - y.twist, F);
    F += Kiw_.cwiseProduct(state_.head<6>()).cwiseMax(-limit_).cwiseMin(limit_);
    distribute(F);
    return finish();
  }

  void reset() override {
    Controller::reset();
    state_.setZero();
    e_prev_.setZero();
  }

 private:
  cdpr::Vec6 Kiw_;
  double limit_;
  cdpr::Vec6 e_prev_ = cdpr::Vec6::Zero();  ///< the error of the latest call
};

bool check_pid_options(const cdpr::OptionValues& o, std::string* why) {
  const cdpr::Vec6 k = o.vec6("Kiw");
  if (!k.allFinite() || (k.array() < 0.0).any()) {
    if (why) *why = "Kiw: expected finite gains >= 0";
    return false;
  }
  if (!(o.number("integral_limit") >= 0.0)) {
    if (why) *why = "integral_limit: expected a bound >= 0";
    return false;
  }
  return true;
}

}  // namespace

void register_pid_controller() {
  cdpr::ControllerEntry e;
  e.name = "pid";
  e.description = "workspace PID: t = TD(K_pw e + K_vw edot + K_iw int(e) dt + G^)";
  e.options = {
      {"Kiw", cdpr::OptionValue::of_vec6(cdpr::Vec6::Constant(1e5)),
       "workspace integral gain K_iw (diagonal), N/(m s) and N m/(rad s)"},
      {"integral_limit", cdpr::OptionValue::of_number(50.0),
       "anti-windup: bound on each component of K_iw int(e) dt (N, N m)"},
  };
  e.make = &cdpr::make_controller_of<PidController>;
  e.check_options = &check_pid_options;
  cdpr::controller_registry().add(e);
}

}  // namespace example
