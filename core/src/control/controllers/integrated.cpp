// The paper's integrated cascade (section III-A, eqs. 12-14): the IDC wrench distributed, plus
// the joint-space PD on top, t = TD(F_w + F_IDC) + t_j.
#include "cdpr/control/controller.hpp"

namespace cdpr {
namespace {

class IntegratedController final : public Controller {
 public:
  IntegratedController(const RobotModel& m, const ControllerConfig& c) : Controller(m, c) {}
  StateInterface state_interface() const override { return StateInterface::Stateless; }
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    begin_step(y, ref, /*uses_pose=*/true);
    Vec6 F = gravity_wrench(y, ref, true);
    add_workspace_pd(y, ref, F);
    add_idc_feedforward(y, ref, F);
    distribute(F);
    add_joint_pd(y, ref);
    return finish();
  }
};

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::ControllerRegistry, registry) {
  registry.add({{"integrated",
                 "the paper's cascade: t = TD(K_pw e + K_vw edot + M^ xddot_d + G^) + t_j",
                 {},
                 4},
                &cdpr::make_controller_of<cdpr::IntegratedController>,
                /*check_options=*/nullptr,
                /*always_joint_loop=*/true});
}
