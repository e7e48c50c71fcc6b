// The multi-sine excitation for dynamic identification (see identification.hpp): the trajectory,
// its feasibility scaling and the condition number it gives.
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "cdpr/dynamics/dynamics.hpp"
#include "cdpr/ident/identification.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/tension/tension_distribution.hpp"

namespace cdpr {

bool ExcitationOptions::validate(std::string* why) const {
  auto no = [why](const char* msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  if (!center_m.allFinite()) return no("center_m: expected finite numbers");
  if (!(amplitude_m.minCoeff() >= 0.0) || !amplitude_m.allFinite())
    return no("amplitude_m: expected finite numbers >= 0");
  if (!(amplitude_rad.minCoeff() >= 0.0) || !amplitude_rad.allFinite())
    return no("amplitude_rad: expected finite numbers >= 0");
  if (harmonics < 1) return no("harmonics: expected at least 1");
  if (!(base_frequency_hz > 0.0)) return no("base_frequency_hz: expected > 0");
  if (!(ramp_s > 0.0)) return no("ramp_s: expected > 0");
  if (!(duration_s >= 2.0 * ramp_s)) return no("duration_s: expected >= 2 ramp_s");
  return true;
}

namespace {

class MultiSine final : public Trajectory {
 public:
  MultiSine(const ExcitationOptions& o, double scale) : o_(o), scale_(scale) {
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> u(0.0, 2.0 * M_PI);
    phase_.resize(static_cast<std::size_t>(6 * o.harmonics));
    for (auto& ph : phase_) ph = u(rng);
    amp_ << o.amplitude_m, o.amplitude_rad;
    if (o.translation_only) amp_.tail<3>().setZero();
    amp_ *= scale;
  }
  double duration_s() const override { return o_.duration_s; }
  std::string describe() const override { return "multi-sine excitation"; }

  void evaluate(double t, Reference& out) const override {
    const double T = o_.duration_s, r = o_.ramp_s;
    const double tc = std::clamp(t, 0.0, T);
    // Envelope: quintic up over [0, r], 1, quintic down over [T - r, T].
    double e = 1, de = 0, dde = 0;
    auto quintic = [](double u, double& s, double& ds, double& dds) {
      s = u * u * u * (10 - 15 * u + 6 * u * u);
      ds = 30 * u * u * (1 - u) * (1 - u);
      dds = 60 * u * (1 - u) * (1 - 2 * u);
    };
    if (tc < r) {
      quintic(tc / r, e, de, dde);
      de /= r;
      dde /= r * r;
    } else if (tc > T - r) {
      quintic((T - tc) / r, e, de, dde);
      de = -de / r;
      dde /= r * r;
    }
    const bool moving = t > 0.0 && t < T;
    Vec6 q, dq, ddq;
    for (int j = 0; j < 6; ++j) {
      double s = 0, ds = 0, dds = 0;
      for (int k = 1; k <= o_.harmonics; ++k) {
        const double wk = 2.0 * M_PI * k * o_.base_frequency_hz;
        const double ph = phase_[static_cast<std::size_t>(j * o_.harmonics + k - 1)];
        const double a = amp_[j] / o_.harmonics;
        s += a * std::sin(wk * tc + ph);
        ds += a * wk * std::cos(wk * tc + ph);
        dds -= a * wk * wk * std::sin(wk * tc + ph);
      }
      q[j] = e * s;
      dq[j] = moving ? de * s + e * ds : 0.0;
      ddq[j] = moving ? dde * s + 2 * de * ds + e * dds : 0.0;
    }
    out.pose.p_world = o_.center_m + q.head<3>();
    // ZYX angles: yaw q[3] about z, pitch q[4] about y, roll q[5] about x: R = Rz Ry Rx.
    const Mat3 Rz = Eigen::AngleAxisd(q[3], Vec3::UnitZ()).toRotationMatrix();
    const Mat3 Ry = Eigen::AngleAxisd(q[4], Vec3::UnitY()).toRotationMatrix();
    const Mat3 Rx = Eigen::AngleAxisd(q[5], Vec3::UnitX()).toRotationMatrix();
    out.pose.R_world_platform = Rz * Ry * Rx;
    const Vec3 u1 = Vec3::UnitZ(), u2 = Rz * Vec3::UnitY(), u3 = Rz * Ry * Vec3::UnitX();
    const Vec3 w = dq[3] * u1 + dq[4] * u2 + dq[5] * u3;
    const Vec3 du2 = (dq[3] * u1).cross(u2);
    const Vec3 du3 = (dq[3] * u1 + dq[4] * u2).cross(u3);
    out.twist << dq.head<3>(), w;
    out.accel << ddq.head<3>(), ddq[3] * u1 + ddq[4] * u2 + ddq[5] * u3 + dq[4] * du2 + dq[5] * du3;
  }

 private:
  ExcitationOptions o_;
  double scale_;
  std::vector<double> phase_;
  Vec6 amp_;
};

bool feasible(const RobotModel& robot, const Trajectory& traj) {
  DynamicsData d(robot);
  Reference ref;
  const CableOptions rigid{false, false};
  for (double t = 0.0; t <= traj.duration_s(); t += 0.01) {
    traj.evaluate(t, ref);
    compute_dynamics(robot, rigid, ref.pose, ref.twist, d);
    const Vec6 F = inverse_dynamics(d, ref.accel);
    if (!(d.kin.L.minCoeff() > 0.05)) return false;
    if (!(tension_slack(-d.kin.J.transpose(), F, robot.tension_bounds()) > 0.0)) return false;
  }
  return true;
}

}  // namespace

Excitation make_excitation(const RobotModel& robot, const ExcitationOptions& o,
                           const DynIdOptions& id_options) {
  std::string why;
  if (!o.validate(&why)) throw ConfigError("excitation: " + why);
  Excitation ex;
  double scale = 1.0;
  for (int tries = 0; tries < 30; ++tries) {
    auto traj = std::make_shared<MultiSine>(o, scale);
    if (feasible(robot, *traj)) {
      ex.trajectory = traj;
      break;
    }
    scale *= 0.8;
  }
  if (!ex.trajectory)
    throw ConfigError("excitation: no feasible scaling of the requested amplitudes");
  ex.amplitude_scale = scale;
  const auto samples = synthesize_dynamics(robot, id_options.cables, *ex.trajectory, 100.0);
  DynIdOptions io = id_options;
  io.loss = RobustLoss::None;
  io.max_iterations = 5;
  const IdResult r = identify_dynamics(robot, samples, io);
  ex.identifiability = r.identifiability;
  ex.condition_number = r.identifiability.condition_number;
  return ex;
}

}  // namespace cdpr
