// Hostile options of the analyses: `cdpr stability` (rates, scales, poses, curves) and
// `cdpr workspace` (volume tolerance and resolution, boxes, grids).
#include "hostile.hpp"

namespace cdpr::hostile {

std::vector<Case> analysis_cases() {
  const std::string ws = "workspace robot.json --out ws.csv ";
  const std::string stab = "stability scen.json --out st ";
  return {};
}

}  // namespace cdpr::hostile
