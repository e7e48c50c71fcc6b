// Workspace PID: t = TD(K_pw e + K_vw edot + K_iw ∫e dt + G^), the library's workspace PD plus
// integral action, composed from the building blocks of cdpr::Controller.
//
// Why: under a constant disturbance wrench d the PD settles where K_pw e = -d (the steady-state
// error |e| = |d| / K_pw per axis); the integral keeps growing while e != 0, so at rest it
// supplies -d and e -> 0.
//
// How the integral is kept: compute() is called at every RK4 stage (continuous control: times
// t, t+h/2, t+h/2, t+h, then t+h again for the next step's first stage, with the stages at
// trial states) or once per sample (sampled control). The integral is a state outside the
// plant's RK4 state, so it is advanced only when the reference time ref.t_s moves forward, by
// the rectangle rule with the error of the latest call at the previous time:
//   I += e_prev (t - t_prev).
// Stages at the same time only replace e_prev; under continuous control this integrates the
// error of the first and third stages over each half step (first-order accurate, plenty for a
// slow integral); under sampled control it is forward Euler over the sample period, exact for
// the zero-order hold. A time going backwards means a new run: the state is reset.
// Anti-windup: each component of K_iw I is clipped to ±integral_limit (N, N m).
#include "pid_controller.hpp"

#include <cdpr/control/controller.hpp>
#include <cdpr/model/so3.hpp>
#include <memory>

namespace example {
namespace {

class PidController final : public cdpr::Controller {
 public:
  PidController(const cdpr::RobotModel& m, const cdpr::ControllerConfig& c)
      : Controller(m, c), Kiw_(c.options.vec6("Kiw")), limit_(c.options.number("integral_limit")) {}

  const cdpr::ControlOutput& compute(const cdpr::Measurement& y,
                                     const cdpr::Reference& ref) override {
    begin_step(y, ref, /*uses_pose=*/true);
    const cdpr::Vec6 e = cdpr::pose_error(ref.pose, y.pose);
    if (!started_ || ref.t_s < t_prev_) {
      reset();
      started_ = true;
    } else if (ref.t_s > t_prev_) {
      integral_ += e_prev_ * (ref.t_s - t_prev_);
    }
    t_prev_ = ref.t_s;
    e_prev_ = e;

    cdpr::Vec6 F = gravity_wrench(y, ref, true);
    add_workspace_pd(y, ref, F);
    F += Kiw_.cwiseProduct(integral_).cwiseMax(-limit_).cwiseMin(limit_);
    distribute(F);
    return finish();
  }

  void reset() override {
    integral_.setZero();
    e_prev_.setZero();
    t_prev_ = 0.0;
    started_ = false;
  }

 private:
  cdpr::Vec6 Kiw_;
  double limit_;
  cdpr::Vec6 integral_ = cdpr::Vec6::Zero();  ///< ∫e dt (m s, rad s)
  cdpr::Vec6 e_prev_ = cdpr::Vec6::Zero();
  double t_prev_ = 0.0;
  bool started_ = false;
};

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
  e.make = [](const cdpr::RobotModel& m, const cdpr::ControllerConfig& c) {
    const cdpr::Vec6 Kiw = c.options.vec6("Kiw");
    if (!Kiw.allFinite() || (Kiw.array() < 0.0).any())
      throw cdpr::OptionError("Kiw", "expected finite gains >= 0");
    if (!(c.options.number("integral_limit") >= 0.0))
      throw cdpr::OptionError("integral_limit", "expected a bound >= 0");
    return std::unique_ptr<cdpr::Controller>(new PidController(m, c));
  };
  cdpr::controller_registry().add(e);
}

}  // namespace example
