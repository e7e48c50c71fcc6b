// The robot description: geometry, inertia and limits. Immutable once built.
//
// A RobotModel is shared read-only between threads (Pinocchio's Model/Data split): all
// per-evaluation scratch lives in the *Data structs of the algorithms. No JSON here: the robot
// file is read by cdpr/io/robot_json.hpp.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "cdpr/model/drive_params.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/pulley_params.hpp"
#include "cdpr/model/types.hpp"

namespace cdpr {

/// Per-cable overrides of the robot-wide defaults of RobotParams; an empty field takes the
/// default (docs/ROBOTS.md).
struct CableLimits {
  std::optional<double> t_min_N, t_max_N;            ///< tension bounds
  std::optional<double> length_min_m, length_max_m;  ///< cable length range (winch, drum)
  std::optional<double> diameter_m;
};

/// Plain parameters of a robot. Edit a copy and build a new RobotModel from it to perturb a
/// model (the controller's model and the plant's "true" model are separate instances).
struct RobotParams {
  std::string name = "robot";
  Vec3 frame_half_extent_m = Vec3(1.0, 2.0, 0.5);  ///< x / y / z half sizes of the frame
  double platform_half_size_m = 0.1;
  double mass_kg = 5.0;
  Mat3 inertia_kg_m2 = 0.033 * Mat3::Identity();  ///< about the centre of mass, in frame B
  Vec3 com_platform_m = Vec3::Zero();             ///< centre of mass in B (G is the origin)
  double cable_density_kg_per_m = 0.007;
  double t_min_N = 10.0;      ///< default lower tension bound of every cable
  double t_max_N = 500.0;     ///< default upper tension bound
  double length_min_m = 0.0;  ///< default length range
  double length_max_m = std::numeric_limits<double>::infinity();  ///< (infinity: no limit)
  /// Default cable diameter. No source gives it for the paper's robot; 2 mm is a placeholder
  /// of the right order for its 0.007 kg/m cable (docs/ROBOTS.md).
  double cable_diameter_m = 0.002;
  Vec3 gravity_m_s2 = Vec3(0.0, 0.0, -kGravity_m_s2);
  /// Axial stiffness and damping of the cables; used only by the elastic cable models
  /// (docs/MODEL.md §Elastic cables and winches). Default: inextensible.
  CableElasticity elasticity;
  /// The winches, used only with the scenario's plant.drive "winch".
  WinchParams winch;
  std::vector<Vec3> frame_anchors_m;      ///< a_i in A
  std::vector<Vec3> platform_anchors_m;   ///< b_i in B
  std::vector<CableLimits> cable_limits;  ///< empty (all defaults) or one entry per cable
  /// Optional pulley at each frame anchor: empty (no pulleys) or one entry per cable.
  std::vector<std::optional<PulleyParams>> pulleys;
  std::string source;  ///< free text: where the numbers come from
  /// Free-text remarks on the numbers (assumptions, defaults an importer chose); not used.
  std::vector<std::string> notes;
};

class RobotModel {
 public:
  /// Validates `params`; throws ConfigError "<source>: <field>: <problem>" on any failure.
  explicit RobotModel(RobotParams params, const std::string& source = "robot");

  int num_cables() const { return m_; }
  const RobotParams& params() const { return params_; }
  const std::string& name() const { return params_.name; }

  const Mat3M& frame_anchors() const { return a_; }     ///< 3 x m, columns a_i (world)
  const Mat3M& platform_anchors() const { return b_; }  ///< 3 x m, columns b_i (platform)
  double mass_kg() const { return params_.mass_kg; }
  const Mat3& inertia_kg_m2() const { return params_.inertia_kg_m2; }
  const Vec3& com_platform_m() const { return params_.com_platform_m; }
  double cable_density_kg_per_m() const { return params_.cable_density_kg_per_m; }
  /// Per-cable limits (m entries each): the cable's own value, else the robot-wide default.
  const TensionBounds& tension_bounds() const { return bounds_; }
  const VecM& t_min_N() const { return bounds_.lo; }
  const VecM& t_max_N() const { return bounds_.hi; }
  const VecM& length_min_m() const { return len_min_; }
  const VecM& length_max_m() const { return len_max_; }
  const VecM& cable_diameter_m() const { return diameter_; }
  const Vec3& gravity_m_s2() const { return params_.gravity_m_s2; }

  /// Pulleys (docs/MODEL.md §Pulleys): whether any cable has one, whether cable i has one, and
  /// its radius and unit swivel axis (radius 0 and axis 0 for a cable without one).
  bool has_pulleys() const { return has_pulleys_; }
  bool has_pulley(int i) const { return pulley_mask_[static_cast<std::size_t>(i)]; }
  const VecM& pulley_radii() const { return pulley_r_; }
  const Mat3M& pulley_axes() const { return pulley_axis_; }

  /// Gravity-holding wrench G = -[m g; c x m g] (so that M xddot + H + G = W t + w_d).
  /// For the default robot (c = 0, g = -9.81 z) this is [0, 0, m g, 0, 0, 0]
  /// (docs/MODEL.md §Conventions).
  Vec6 gravity_wrench(const Mat3& R_world_platform) const;

 private:
  RobotParams params_;
  int m_ = 0;
  Mat3M a_, b_;
  bool has_pulleys_ = false;
  std::array<bool, kMaxCables> pulley_mask_{};
  VecM pulley_r_;
  Mat3M pulley_axis_;
  TensionBounds bounds_;
  VecM len_min_, len_max_, diameter_;
};

/// The robot of docs/MODEL.md §Default robot built in code (the same numbers as
/// robots/kntu_cdrpm.json), for tests and benchmarks that must not depend on the working
/// directory.
RobotParams default_robot_params();

/// The motions of the platform that the cable Jacobian J (rows [s_i^T, (b_i x s_i)^T], length
/// rates per twist (v, w)) does not resist, in words: "the cables cannot resist rotation about
/// z", "... translation along z, a mix of translation along y and rotation about x or ...". The
/// null space is that of the smallest singular value(s) of J with rotations scaled by
/// `length_m` (a rotation counts by how far it moves a point that far from the centre); each
/// lost motion is the twist of that space nearest one axis, its components of at least a
/// quarter of the largest named.
std::string lost_motions_in_words(const MatM6& J, double length_m);

}  // namespace cdpr
