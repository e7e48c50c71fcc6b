// Joint-space PD (Kawamura et al.; paper section III): t = TD(G^) + t_j. It measures only the
// cable lengths and rates, so the distribution runs at the desired pose.
#include "cdpr/control/controller.hpp"

namespace cdpr {
namespace {

class JointController final : public Controller {
 public:
  JointController(const RobotModel& m, const ControllerConfig& c) : Controller(m, c) {}
  StateInterface state_interface() const override { return StateInterface::Stateless; }
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    begin_step(y, ref, /*uses_pose=*/false);
    distribute(gravity_wrench(y, ref, false));
    add_joint_pd(y, ref);
    return finish();
  }
};

}  // namespace
}  // namespace cdpr

CDPR_REGISTER_BUILTIN(cdpr::ControllerRegistry, registry) {
  registry.add(
      {{"joint", "joint-space PD: t = TD(G^) + K_pj (L - L_d) + K_vj (Ldot - Ldot_d)", {}, 1},
       &cdpr::make_controller_of<cdpr::JointController>,
       /*check_options=*/nullptr,
       /*always_joint_loop=*/true});
}
