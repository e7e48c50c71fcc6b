// Workspace PD (paper section III): t = TD(K_pw e + K_vw edot + G^).
#include "cdpr/control/controller.hpp"

namespace cdpr {
namespace {

class WorkspaceController final : public Controller {
 public:
  WorkspaceController(const RobotModel& m, const ControllerConfig& c) : Controller(m, c) {}
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    begin_step(y, ref, /*uses_pose=*/true);
    Vec6 F = gravity_wrench(y, ref, true);
    add_workspace_pd(y, ref, F);
    distribute(F);
    return finish();
  }
};

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::ControllerRegistry, registry) {
  cdpr::ControllerEntry e;
  e.name = "workspace";
  e.description = "workspace PD: t = TD(K_pw e + K_vw edot + G^)";
  e.rank = 2;
  e.make = [](const cdpr::RobotModel& m, const cdpr::ControllerConfig& c) {
    return std::unique_ptr<cdpr::Controller>(new cdpr::WorkspaceController(m, c));
  };
  registry.add(e);
}
