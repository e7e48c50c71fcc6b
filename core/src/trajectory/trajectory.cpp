// Analytic trajectories (helix, hold, point-to-point) and the trajectory registry.
// The sampled (CSV) trajectory is in trajectory_csv.cpp.
#include "cdpr/trajectory/trajectory.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>

#include "cdpr/model/so3.hpp"

namespace cdpr {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRotationTol = 1e-9;  // max |R^T R - I| accepted for a given rotation

std::string fmt(double v) {  // shortest text that reads back as v
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string fmt(const Vec3& v) {
  return "[" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + "]";
}

[[noreturn]] void bad(const std::string& where, const std::string& msg) {
  throw ConfigError(where + ": " + msg);
}

void check_rotation(const std::string& where, const Mat3& R) {
  if (!R.allFinite()) bad(where, "expected finite numbers");
  if (!(orthonormality_error(R) <= kRotationTol) || !(R.determinant() > 0.0))
    bad(where, "expected a rotation matrix (orthonormal, det +1)");
}

/// The rest-to-rest quintic s(u) = 10u^3 - 15u^4 + 6u^5 with u = clamp(t / T, 0, 1), and its
/// time derivatives. s' and s'' vanish at u = 0 and u = 1, so the motion starts and ends at
/// rest with zero acceleration; outside [0, T] the clamp holds s at 0 or 1.
struct Scaling {
  double s, sd, sdd;
};

Scaling quintic_scaling(double t_s, double T_s) {
  if (!(t_s > 0.0)) return {0.0, 0.0, 0.0};  // also catches NaN: hold the start
  if (t_s >= T_s) return {1.0, 0.0, 0.0};
  const double u = t_s / T_s;
  const double u2 = u * u;
  return {u2 * u * (10.0 + u * (-15.0 + 6.0 * u)), 30.0 * u2 * (1.0 - u) * (1.0 - u) / T_s,
          60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (T_s * T_s)};
}

class Helix final : public Trajectory {
 public:
  explicit Helix(const HelixParams& p) : p_(p), axis_(p.axis.normalized()) {}

  void evaluate(double t_s, Reference& out) const override {
    const Scaling sc = quintic_scaling(t_s, p_.duration_s);
    const double k = 2.0 * kPi * p_.turns;  // theta = k s
    const double th = k * sc.s, thd = k * sc.sd, thdd = k * sc.sdd;
    const double c = std::cos(th), sn = std::sin(th);
    const double r = p_.radius_m, h = p_.height_m;
    out.pose.p_world = p_.p0_m + Vec3(r * (c - 1.0), r * sn, h * sc.s);
    out.twist.head<3>() = Vec3(-r * sn * thd, r * c * thd, h * sc.sd);
    out.accel.head<3>() = Vec3(-r * (c * thd * thd + sn * thdd),  //
                               r * (-sn * thd * thd + c * thdd), h * sc.sdd);
    // R = exp(phi axis) R0 with phi = A sin theta. The axis is fixed in the world and applied
    // on the left, so Rdot R^T = [phi' axis]x: omega = phi' axis and omega_dot = phi'' axis.
    const double A = p_.amplitude_rad;
    const double phi = A * sn;
    const double phid = A * c * thd;
    const double phidd = A * (-sn * thd * thd + c * thdd);
    out.pose.R_world_platform = exp_so3(phi * axis_) * p_.R0;
    out.twist.tail<3>() = phid * axis_;
    out.accel.tail<3>() = phidd * axis_;
  }

  double duration_s() const override { return p_.duration_s; }

  std::string describe() const override {
    return "helix(p0 = " + fmt(p_.p0_m) + " m, r = " + fmt(p_.radius_m) +
           " m, h = " + fmt(p_.height_m) + " m, n = " + fmt(p_.turns) +
           ", T = " + fmt(p_.duration_s) + " s, axis = " + fmt(axis_) +
           ", A = " + fmt(p_.amplitude_rad) + " rad)";
  }

 private:
  HelixParams p_;
  Vec3 axis_;
};

class Hold final : public Trajectory {
 public:
  Hold(const Pose& pose, double duration_s) : pose_(pose), duration_s_(duration_s) {}

  void evaluate(double /*t_s*/, Reference& out) const override {
    out.pose = pose_;
    out.twist.setZero();
    out.accel.setZero();
  }
  double duration_s() const override { return duration_s_; }
  std::string describe() const override {
    return "hold(p = " + fmt(pose_.p_world) +
           " m, rotation vector = " + fmt(log_so3(pose_.R_world_platform)) + " rad, " +
           fmt(duration_s_) + " s)";
  }

 private:
  Pose pose_;
  double duration_s_;
};

class PointToPoint final : public Trajectory {
 public:
  PointToPoint(const Pose& from, const Pose& to, double duration_s)
      : from_(from),
        dp_(to.p_world - from.p_world),
        phi_(log_so3(to.R_world_platform * from.R_world_platform.transpose())),
        T_(duration_s) {}

  void evaluate(double t_s, Reference& out) const override {
    const Scaling sc = quintic_scaling(t_s, T_);
    out.pose.p_world = from_.p_world + sc.s * dp_;
    // exp(s phi) keeps the world-frame axis of phi fixed, so omega = s' phi, omega_dot = s'' phi.
    out.pose.R_world_platform = exp_so3(sc.s * phi_) * from_.R_world_platform;
    out.twist.head<3>() = sc.sd * dp_;
    out.twist.tail<3>() = sc.sd * phi_;
    out.accel.head<3>() = sc.sdd * dp_;
    out.accel.tail<3>() = sc.sdd * phi_;
  }
  double duration_s() const override { return T_; }
  std::string describe() const override {
    return "point_to_point(p0 = " + fmt(from_.p_world) + " m, dp = " + fmt(dp_) +
           " m, rotation = " + fmt(phi_) + " rad, T = " + fmt(T_) + " s)";
  }

 private:
  Pose from_;
  Vec3 dp_;
  Vec3 phi_;  // vee(log(R1 R0^T)), |phi| <= pi
  double T_;
};

}  // namespace

void HelixParams::validate() const {
  const std::string w = "helix";
  if (!p0_m.allFinite()) bad(w + ": p0_m", "expected finite numbers, got " + fmt(p0_m));
  check_rotation(w + ": R0", R0);
  if (!(std::isfinite(radius_m) && radius_m >= 0.0))
    bad(w + ": radius_m", "expected a finite radius >= 0, got " + fmt(radius_m));
  if (!std::isfinite(height_m)) bad(w + ": height_m", "expected a finite number");
  if (!std::isfinite(turns)) bad(w + ": turns", "expected a finite number");
  if (!(std::isfinite(duration_s) && duration_s > 0.0))
    bad(w + ": duration_s", "expected a positive finite duration, got " + fmt(duration_s));
  if (!axis.allFinite() || !(axis.norm() > 0.0))
    bad(w + ": axis", "expected a finite nonzero vector, got " + fmt(axis));
  if (!std::isfinite(amplitude_rad)) bad(w + ": amplitude_rad", "expected a finite number");
}

std::unique_ptr<Trajectory> make_helix(const HelixParams& params) {
  params.validate();
  return std::make_unique<Helix>(params);
}

std::unique_ptr<Trajectory> make_hold(const Pose& pose, double duration_s) {
  if (!pose.p_world.allFinite()) bad("hold: p_m", "expected finite numbers");
  check_rotation("hold: R", pose.R_world_platform);
  if (!(std::isfinite(duration_s) && duration_s >= 0.0))
    bad("hold: duration_s", "expected a finite duration >= 0, got " + fmt(duration_s));
  return std::make_unique<Hold>(pose, duration_s);
}

std::unique_ptr<Trajectory> make_point_to_point(const Pose& from, const Pose& to,
                                                double duration_s) {
  if (!from.p_world.allFinite()) bad("point_to_point: p0_m", "expected finite numbers");
  if (!to.p_world.allFinite()) bad("point_to_point: p1_m", "expected finite numbers");
  check_rotation("point_to_point: R0", from.R_world_platform);
  check_rotation("point_to_point: R1", to.R_world_platform);
  if (!(std::isfinite(duration_s) && duration_s > 0.0))
    bad("point_to_point: duration_s",
        "expected a positive finite duration, got " + fmt(duration_s));
  return std::make_unique<PointToPoint>(from, to, duration_s);
}

namespace detail {
void register_builtin_trajectories(TrajectoryRegistry& r);  // generated by the build
}

TrajectoryRegistry& trajectory_registry() {
  static TrajectoryRegistry r =
      make_builtin_registry<TrajectoryEntry>("trajectory", detail::register_builtin_trajectories);
  return r;
}

}  // namespace cdpr
