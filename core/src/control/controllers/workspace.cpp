// Workspace PD (paper section III): t = TD(K_pw e + K_vw edot + G^).
#include "cdpr/control/controller.hpp"

namespace cdpr {
namespace {

class WorkspaceController final : public Controller {
 public:
  WorkspaceController(const RobotModel& m, const ControllerConfig& c) : Controller(m, c) {}
  StateInterface state_interface() const override { return StateInterface::Stateless; }
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    begin_step(y, ref, /*uses_pose=*/true);
    Vec6 F = gravity_wrench(y, ref, true);
    add_workspace_pd(y, ref, F);
    distribute(F);
    if (config_.joint_loop) add_joint_pd(y, ref);
    return finish();
  }
};

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::ControllerRegistry, registry) {
  registry.add({{"workspace", "workspace PD: t = TD(K_pw e + K_vw edot + G^)", {}, 2},
                &cdpr::make_controller_of<cdpr::WorkspaceController>});
}
