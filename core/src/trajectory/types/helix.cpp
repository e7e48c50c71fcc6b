// The paper's cylindrical path as a helix that starts and ends at rest (docs/MODEL.md
// §Trajectory).
#include "cdpr/trajectory/trajectory.hpp"

CDPR_REGISTER_BUILTIN(cdpr::TrajectoryRegistry, registry) {
  using cdpr::OptionValue;
  const cdpr::HelixParams d;
  cdpr::TrajectoryEntry e;
  e.name = "helix";
  e.description = "helix p0 + [r (cos th - 1), r sin th, h s] with a wobble Rot(axis, A sin th)";
  e.rank = 1;
  e.options = {
      {"p0_m", OptionValue::of_vec3(d.p0_m), "start position (m)"},
      {"q0_wxyz", OptionValue::of_quat(1, 0, 0, 0), "start orientation"},
      {"radius_m", OptionValue::of_number(d.radius_m), "r, >= 0"},
      {"height_m", OptionValue::of_number(d.height_m), "h, the rise over the motion"},
      {"turns", OptionValue::of_number(d.turns), "n (negative: clockwise seen from +z)"},
      {"duration_s", OptionValue::of_number(d.duration_s), "T, > 0"},
      {"axis", OptionValue::of_vec3(cdpr::Vec3(1, 1, 1)), "wobble axis (world), nonzero"},
      {"amplitude_rad", OptionValue::of_number(d.amplitude_rad), "wobble amplitude A"},
  };
  e.make = [](const cdpr::OptionValues& o) {
    cdpr::HelixParams p;
    p.p0_m = o.vec3("p0_m");
    p.R0 = o.quat("q0_wxyz").toRotationMatrix();
    p.radius_m = o.number("radius_m");
    if (p.radius_m < 0.0)
      throw cdpr::OptionError("radius_m",
                              "expected a radius >= 0, got " + cdpr::format_shortest(p.radius_m));
    p.height_m = o.number("height_m");
    p.turns = o.number("turns");
    p.duration_s = o.number("duration_s");
    if (!(p.duration_s > 0.0))
      throw cdpr::OptionError(
          "duration_s", "expected a positive duration, got " + cdpr::format_shortest(p.duration_s));
    p.axis = o.vec3("axis");
    if (!(p.axis.norm() > 0.0))
      throw cdpr::OptionError("axis", "expected a nonzero vector, got [0, 0, 0]");
    p.amplitude_rad = o.number("amplitude_rad");
    return cdpr::make_helix(p);
  };
  registry.add(e);
}
