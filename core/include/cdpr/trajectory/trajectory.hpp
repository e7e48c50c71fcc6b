// Desired platform motions: the paper's helix (docs/MODEL.md §Trajectory),
// a hold, a rest-to-rest point-to-point move and sampled paths read from CSV.
//
// A Trajectory is immutable after construction and may be shared read-only between threads.
// evaluate() neither allocates nor throws: it runs at every RK4 stage of the control loop.
// All bad input is rejected when the trajectory is built, with a ConfigError.
//
// The JSON form ({"type": <a trajectory registry name>, <its options>}) is read by
// cdpr/io/trajectory_json.hpp; `cdpr list trajectories` prints every type with its options.
// Orientations are unit quaternions [w, x, y, z] (|q| within 1e-6 of 1), never Euler angles.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cdpr/model/errors.hpp"
#include "cdpr/model/types.hpp"
#include "cdpr/registry/registry.hpp"

namespace cdpr {

/// Desired motion at one instant. twist = [v_G; omega] (world frame), accel = [a_G; omega_dot]
/// (world frame).
struct Reference {
  Pose pose;
  Vec6 twist = Vec6::Zero();
  Vec6 accel = Vec6::Zero();
  /// Time of this reference (s). The simulator sets it before each controller call, so a
  /// controller with state (an integrator) can tell the RK4 stages and the steps apart;
  /// Trajectory::evaluate need not set it.
  double t_s = 0.0;
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  /// Must not allocate or throw (called inside the control loop at every RK4 stage).
  virtual void evaluate(double t_s, Reference& out) const = 0;
  /// Motion time; after it the reference holds still.
  virtual double duration_s() const = 0;
  virtual std::string describe() const = 0;
  /// Times of the path's own samples or corners, if it has any (a CSV path's rows): the
  /// pre-flight check (cdpr/sim/preflight.hpp) checks them besides its 100 Hz samples.
  virtual std::vector<double> waypoint_times_s() const { return {}; }
};

/// The helix of docs/MODEL.md §Trajectory, with its defaults:
///   u = clamp(t / T, 0, 1), s = 10u^3 - 15u^4 + 6u^5, theta = 2 pi n s,
///   p = p0 + [r (cos theta - 1), r sin theta, h s],  R = Rot(axis, A sin theta) R0.
struct HelixParams {
  Vec3 p0_m = Vec3(0.0, 0.0, -0.1);
  Mat3 R0 = Mat3::Identity();  ///< ^A R_B at t = 0
  double radius_m = 0.2;       ///< r, >= 0
  double height_m = 0.2;       ///< h, the rise over the whole motion (any sign)
  double turns = 1.0;          ///< n (any sign; negative turns clockwise seen from +z)
  double duration_s = 4.0;     ///< T, > 0
  Vec3 axis = Vec3(1.0, 1.0, 1.0).normalized();  ///< world-frame wobble axis, normalised on use
  double amplitude_rad = 0.1;                    ///< A

  /// Throws ConfigError "helix: <field>: <problem>" (non-finite values, r < 0, T <= 0, zero
  /// axis, R0 not a rotation).
  void validate() const;
};

/// Time after the end of the motion that a simulation should run on (docs/MODEL.md
/// §Trajectory: T + 0.5 s).
inline constexpr double kSettleTime_s = 0.5;

/// Throws ConfigError on invalid parameters (see HelixParams::validate).
std::unique_ptr<Trajectory> make_helix(const HelixParams& params);
/// Constant pose, zero twist; duration_s() returns `duration_s` (>= 0), the intended hold time.
std::unique_ptr<Trajectory> make_hold(const Pose& pose, double duration_s = 0.0);
/// Rest-to-rest move with the quintic time scaling s(u) of the helix: p = p0 + (p1 - p0) s,
/// R = exp(s log(R1 R0^T)) R0 (world-frame rotation vector, the short way round).
/// Throws ConfigError unless duration_s > 0 and both rotations are orthonormal.
std::unique_ptr<Trajectory> make_point_to_point(const Pose& from, const Pose& to,
                                                double duration_s);

/// A sampled trajectory. The file has a header row naming the columns (any order):
///   t, x, y, z, qw, qx, qy, qz                      required (s, m, unit quaternion w-first)
///   vx, vy, vz, wx, wy, wz                          optional, all six or none (m/s, rad/s)
///   ax, ay, az, alphax, alphay, alphaz              optional, all six or none (m/s^2, rad/s^2)
/// Twist and acceleration are world-frame, as in Reference. Blank lines and lines starting
/// with '#' are skipped; errors name the file line ("row"), counting the header as row 1.
///
/// Between samples: without derivative columns, a cubic smoothing spline (smoothing_s3 = lambda
/// of sum (y_i - f(t_i))^2 + lambda int f''^2 dt; 0 = interpolating natural cubic spline) of
/// each of x, y, z and of the quaternion components (signs made continuous first). With
/// derivative columns, quintic Hermite pieces match the samples and their given derivatives
/// exactly; a missing group is taken from the spline at the samples. The rotation is that of
/// the normalised quaternion spline; omega = 2 qdot q^* (world frame) and alpha its derivative.
/// Before the first and after the last sample the end pose is held at rest.
/// duration_s() is the last sample time. Throws ConfigError on any bad input.
std::unique_ptr<Trajectory> load_csv_trajectory(const std::string& path, double smoothing_s3 = 0.0);

/// Trajectory registry entry: builds a trajectory from its options (paths already resolved).
/// Throws OptionError naming the option for a bad value.
struct TrajectoryEntry : EntryInfo {
  std::unique_ptr<Trajectory> (*make)(const OptionValues& options) = nullptr;
};
using TrajectoryRegistry = Registry<TrajectoryEntry>;
/// Built-ins: helix, hold, point_to_point, csv (core/src/trajectory/types/, one file each).
TrajectoryRegistry& trajectory_registry();

/// Recommended simulation end time: duration_s() + kSettleTime_s (helix: T + 0.5 s).
inline double recommended_end_time_s(const Trajectory& traj) {
  return traj.duration_s() + kSettleTime_s;
}

}  // namespace cdpr
