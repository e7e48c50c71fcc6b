// A constant pose: regulation runs and workspace samples.
#include "cdpr/trajectory/trajectory.hpp"

CDPR_REGISTER_BUILTIN(cdpr::TrajectoryRegistry, registry) {
  using cdpr::OptionValue;
  cdpr::TrajectoryEntry e;
  e.name = "hold";
  e.description = "a constant pose at rest";
  e.rank = 2;
  e.options = {
      {"p_m", OptionValue::of_vec3(cdpr::Vec3::Zero()), "position (m)", true},
      {"q_wxyz", OptionValue::of_quat(1, 0, 0, 0), "orientation"},
      {"duration_s", OptionValue::of_number(0.0), "intended hold time, >= 0"},
  };
  e.make = [](const cdpr::OptionValues& o) {
    cdpr::Pose pose;
    pose.p_world = o.vec3("p_m");
    pose.R_world_platform = o.quat("q_wxyz").toRotationMatrix();
    const double T = o.number("duration_s");
    if (T < 0.0)
      throw cdpr::OptionError("duration_s",
                              "expected a duration >= 0, got " + cdpr::format_shortest(T));
    return cdpr::make_hold(pose, T);
  };
  registry.add(e);
}
