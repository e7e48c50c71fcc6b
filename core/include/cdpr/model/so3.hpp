// Rotation utilities on SO(3): exponential, logarithm, and the pose error of
// docs/MODEL.md §Conventions.
#pragma once

#include "cdpr/model/types.hpp"

namespace cdpr {

/// Rodrigues' formula: exp([phi]x), phi a rotation vector (rad).
Mat3 exp_so3(const Vec3& phi_rad);

/// Rotation vector of R (rad), |result| <= pi. Accurate near 0 and near pi.
Vec3 log_so3(const Mat3& R);

/// Pose error e = [p_d - p ; vee(log(R_d R^T))] (world-frame rotation vector).
Vec6 pose_error(const Pose& desired, const Pose& actual);

/// Deviation of R from orthonormality, max |R^T R - I|.
double orthonormality_error(const Mat3& R);

}  // namespace cdpr
