// An optional guide pulley at a cable's frame anchor (docs/MODEL.md §Pulleys).
//
// The frame anchor a_i is the point where the cable, arriving along the swivel axis from the
// winch, first touches the pulley. The pulley turns freely about that axis (its swivel angle
// follows the platform anchor), and its centre sits at a_i + r x_P, x_P the horizontal direction
// (perpendicular to the axis) from a_i toward the platform anchor. Radius 0 is the plain eyelet
// of the paper's model.
#pragma once

#include "cdpr/model/types.hpp"

namespace cdpr {

struct PulleyParams {
  double radius_m = 0.0;  ///< r >= 0
  /// Swivel axis, the direction in which the incoming cable runs at a_i (toward the pulley);
  /// any non-zero length, normalised by RobotModel.
  Vec3 axis = Vec3::UnitZ();
};

}  // namespace cdpr
