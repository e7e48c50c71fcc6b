// A rest-to-rest move with the helix's quintic time scaling.
#include "cdpr/trajectory/trajectory.hpp"

CDPR_REGISTER_BUILTIN(cdpr::TrajectoryRegistry, registry) {
  using cdpr::OptionValue;
  cdpr::TrajectoryEntry e;
  e.name = "point_to_point";
  e.description = "rest-to-rest move p0 -> p1, R0 -> R1 with a quintic time scaling";
  e.rank = 3;
  e.options = {
      {"p0_m", OptionValue::of_vec3(cdpr::Vec3::Zero()), "start position (m)", true},
      {"q0_wxyz", OptionValue::of_quat(1, 0, 0, 0), "start orientation"},
      {"p1_m", OptionValue::of_vec3(cdpr::Vec3::Zero()), "end position (m)", true},
      {"q1_wxyz", OptionValue::of_quat(1, 0, 0, 0), "end orientation"},
      {"duration_s", OptionValue::of_number(1.0), "T, > 0", true},
  };
  e.make = [](const cdpr::OptionValues& o) {
    cdpr::Pose from, to;
    from.p_world = o.vec3("p0_m");
    from.R_world_platform = o.quat("q0_wxyz").toRotationMatrix();
    to.p_world = o.vec3("p1_m");
    to.R_world_platform = o.quat("q1_wxyz").toRotationMatrix();
    const double T = o.number("duration_s");
    if (!(T > 0.0))
      throw cdpr::OptionError("duration_s",
                              "expected a positive duration, got " + cdpr::format_shortest(T));
    return cdpr::make_point_to_point(from, to, T);
  };
  registry.add(e);
}
