// Shared helpers for the tests: seeded random poses and wrenches inside the workspace.
#pragma once

#include <random>

#include "cdpr/model/so3.hpp"
#include "cdpr/model/types.hpp"

namespace cdpr::test {

/// A pose with |x| <= 0.4, |y| <= 1.0, |z| <= 0.2 m and a rotation of at most 0.3 rad: well
/// inside the default frame (half sizes 1 / 2 / 0.5 m) so that no cable is near zero length.
inline Pose random_pose(std::mt19937_64& rng, double max_angle_rad = 0.3) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Pose x;
  x.p_world = Vec3(0.4 * u(rng), 1.0 * u(rng), 0.2 * u(rng));
  Vec3 axis(u(rng), u(rng), u(rng));
  if (axis.norm() < 1e-3) axis = Vec3::UnitZ();
  x.R_world_platform = exp_so3(axis.normalized() * max_angle_rad * std::abs(u(rng)));
  return x;
}

/// x moved by h along twist direction k (0..5): a world translation for k < 3, else the
/// world-frame rotation R -> exp(h e_{k-3}) R, which is what the angular part of xdot means.
/// The central-difference checks of the Jacobians step with it.
inline Pose twist_step(const Pose& x, int k, double h) {
  Pose y = x;
  if (k < 3)
    y.p_world[k] += h;
  else
    y.R_world_platform = exp_so3(h * Vec3::Unit(k - 3)) * x.R_world_platform;
  return y;
}

/// The same bounds [lo, hi] on each of W's cables.
inline TensionBounds bounds(const Mat6M& W, double lo, double hi) {
  return TensionBounds::uniform(static_cast<int>(W.cols()), lo, hi);
}

inline Vec6 random_vec6(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec6 v;
  for (int k = 0; k < 6; ++k) v[k] = scale * u(rng);
  return v;
}

}  // namespace cdpr::test
