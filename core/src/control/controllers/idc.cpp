// Inverse dynamics control, the paper's single-loop baseline: t = TD(F_w + F_IDC),
// F_w = K_pw e + K_vw edot, F_IDC = M^ xddot_d + G^ (paper eqs. 12-13).
#include "cdpr/control/controller.hpp"

namespace cdpr {
namespace {

class IdcController final : public Controller {
 public:
  IdcController(const RobotModel& m, const ControllerConfig& c) : Controller(m, c) {}
  StateInterface state_interface() const override { return StateInterface::Stateless; }
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    begin_step(y, ref, /*uses_pose=*/true);
    Vec6 F = gravity_wrench(y, ref, true);
    add_workspace_pd(y, ref, F);
    add_idc_feedforward(y, ref, F);
    distribute(F);
    if (config_.joint_loop) add_joint_pd(y, ref);
    return finish();
  }
};

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::ControllerRegistry, registry) {
  registry.add(
      {{"idc", "inverse dynamics control: t = TD(K_pw e + K_vw edot + M^ xddot_d + G^)", {}, 3},
       &cdpr::make_controller_of<cdpr::IdcController>});
}
