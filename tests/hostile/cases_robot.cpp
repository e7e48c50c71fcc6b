// Hostile robot fields: geometry, limits, pulleys, winches, cable models.
#include "hostile.hpp"

namespace cdpr::hostile {

std::vector<Case> robot_cases() {
  return {
      {"RobotAnchorSize",
       files({{"r.json", robot_with("/cables/3/frame_anchor_m", {1, 2})}}),
       "robot r.json",
       {"r.json", "cables[3].frame_anchor_m", "got 2"}},
      {"RobotHalfLengthZero",
       files({{"r.json", robot_with("/frame/half_length_m", 0)}}),
       "robot r.json",
       {"r.json", "frame.half_length_m", "got 0"}},
      {"RobotUnknownField",
       files({{"r.json", robot_with("/platform/masss_kg", 5)}}),
       "robot r.json",
       {"r.json", "platform.masss_kg", "unknown field"}},
      {"RobotAnchorString",
       files({{"r.json", robot_with("/cables/0/platform_anchor_m/1", "x")}}),
       "robot r.json",
       {"r.json", "cables[0].platform_anchor_m[1]", "a string"}},
      {"RobotMassNegative",
       files({{"r.json", robot_with("/platform/mass_kg", -1)}}),
       "robot r.json",
       {"r.json", "mass_kg", "-1"}},
      {"RobotTensionOrder",
       files({{"r.json", robot_with("/tension_N/min", 600)}}),
       "robot r.json",
       {"r.json", "tension_N", "600"}},
      {"RobotHugeMass",
       files({{"r.json", robot_with("/platform/mass_kg", 1e308)}}),
       "robot r.json",
       {"r.json", "mass_kg", "1e+308"}},
  };
}

}  // namespace cdpr::hostile
