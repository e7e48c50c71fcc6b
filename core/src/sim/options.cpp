#include "cdpr/sim/options.hpp"

#include <cmath>
#include <utility>

#include "cdpr/model/errors.hpp"

namespace cdpr {

bool SimOptions::validate(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(dt_s > 0.0) || !std::isfinite(dt_s))
    return fail("dt_s: expected a positive step, got " + format_shortest(dt_s));
  if (dt_s < kMinControlPeriod_s)
    return fail("dt_s: expected a step >= 1e-7 s, got " + format_shortest(dt_s));
  if (!std::isfinite(t_end_s)) return fail("t_end_s: expected a finite time");
  if (sampled && !(rate_hz > 0.0 && std::isfinite(rate_hz)))
    return fail("control.rate_hz: expected a positive rate, got " + format_shortest(rate_hz));
  if (sampled && 1.0 / rate_hz < kMinControlPeriod_s)
    return fail("control.rate_hz: expected a period 1/rate_hz >= 1e-7 s (rate <= 1e7 Hz), got " +
                format_shortest(rate_hz) + " Hz");
  if (check_interference &&
      (!(interference_cable_radius_m >= 0.0) || !std::isfinite(interference_cable_radius_m)))
    return fail("interference_cable_radius_m: expected a finite radius >= 0 m, got " +
                format_shortest(interference_cable_radius_m));
  if (delay_samples < 0 || delay_samples > 100)
    return fail("control.delay_samples: expected an integer in 0..100");
  if (!sampled && delay_samples > 0)
    return fail("control.delay_samples: a measurement delay needs \"mode\": \"sampled\"");
  const std::pair<const char*, double> noise[] = {{"noise_length_m", noise_length_m},
                                                  {"noise_position_m", noise_position_m},
                                                  {"noise_rotation_rad", noise_rotation_rad},
                                                  {"encoder_resolution_m", encoder_resolution_m}};
  // Upper bounds: a noise of a metre (or pi rad) on a sensor is no longer a sensor model, and
  // 1e300 overflowed the controller's first command into a non-finite state.
  const double noise_max[] = {1.0, 1.0, 3.141592653589793, 1.0};
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& [name, v] = noise[k];
    if (!(v >= 0.0) || !(v <= noise_max[k]))
      return fail(std::string("control.") + name + ": expected a number in [0, " +
                  format_shortest(noise_max[k]) + "], got " + format_shortest(v));
  }
  if (!sampled && (noise_length_m > 0 || noise_position_m > 0 || noise_rotation_rad > 0 ||
                   encoder_resolution_m > 0))
    return fail(
        "control: measurement noise and quantisation need \"mode\": \"sampled\" (a continuous "
        "controller evaluated at every RK4 stage cannot see a fresh noise sample per stage)");
  if (!(velocity_bandwidth_hz > 0.0) || !(velocity_bandwidth_hz <= 1e7))
    return fail("control.velocity_bandwidth_hz: expected a frequency in (0, 1e7] Hz, got " +
                format_shortest(velocity_bandwidth_hz));
  if (!(velocity_damping > 0.0) || !(velocity_damping <= 100.0))
    return fail("control.velocity_damping: expected a damping ratio in (0, 100], got " +
                format_shortest(velocity_damping));
  if (estimator == EstimatorKind::ForwardKinematics) {
    // The pose is computed from the lengths; a pose sensor's noise has no meaning then.
    const std::pair<const char*, double> pose_noise[] = {
        {"noise_position_m", noise_position_m}, {"noise_rotation_rad", noise_rotation_rad}};
    for (const auto& [name, v] : pose_noise)
      if (v > 0)
        return fail(std::string("control.") + name +
                    ": pose noise applies to \"estimator\": \"true_pose\" only; with "
                    "\"forward_kinematics\" the pose comes from the encoder lengths (use "
                    "noise_length_m), got " +
                    format_shortest(v));
    // Tustin's rule maps the whole imaginary axis below the Nyquist frequency: a corner above
    // it would be squeezed against Nyquist, a differentiator in name only.
    if (sampled && !(velocity_bandwidth_hz < 0.5 * rate_hz))
      return fail(
          "control.velocity_bandwidth_hz: expected a frequency below the Nyquist rate "
          "rate_hz / 2 = " +
          format_shortest(0.5 * rate_hz) +
          " Hz (the discrete differentiator cannot resolve more), got " +
          format_shortest(velocity_bandwidth_hz) + " Hz");
  }
  if (!(diverge_position_m > 0.0))
    return fail("divergence.position_m: expected a positive bound, got " +
                format_shortest(diverge_position_m));
  if (!(diverge_rotation_rad > 0.0))
    return fail("divergence.rotation_rad: expected a positive bound, got " +
                format_shortest(diverge_rotation_rad));
  if (!offset_position_m.allFinite() || !offset_rotation_rad.allFinite())
    return fail("initial_offset: expected finite numbers");
  return true;
}

const char* to_string(EstimatorKind e) {
  return e == EstimatorKind::ForwardKinematics ? "forward_kinematics" : "true_pose";
}

const char* to_string(DriveKind d) { return d == DriveKind::Winch ? "winch" : "ideal"; }

DriveModel resolve_drive_model(const RobotModel& truth, const PlantOptions& plant) {
  DriveModel d;
  d.elastic = plant.cables.elastic;
  d.winch = plant.drive == DriveKind::Winch;
  d.elasticity = plant.drive_params_set ? plant.elasticity : truth.params().elasticity;
  d.winch_params = plant.drive_params_set ? plant.winch : truth.params().winch;
  d.inertia_feedforward = plant.inertia_feedforward;
  d.coulomb_smoothing_m_s = plant.coulomb_smoothing_m_s;
  d.sag = plant.cables.sag;
  const Vec3 g = truth.gravity_m_s2();
  if (g.norm() > 0.0) {
    d.weight_N_per_m = truth.cable_density_kg_per_m() * g.norm();
    d.up = -g / g.norm();
  }
  for (const std::string& why : {check_elasticity(d.elasticity), check_winch(d.winch_params)})
    if (!why.empty()) throw ConfigError("plant: " + why);
  if (!(d.coulomb_smoothing_m_s > 0.0) || !std::isfinite(d.coulomb_smoothing_m_s))
    throw ConfigError("plant: coulomb_smoothing_m_s: expected a speed > 0 m/s, got " +
                      format_shortest(d.coulomb_smoothing_m_s));
  if (d.winch && !d.elastic)
    throw ConfigError(
        "plant: drive: \"winch\" needs an elastic cable model (elastic, "
        "elastic_inertial): an inextensible cable locks the drum to the platform, "
        "got cable_model \"" +
        to_string(plant.cables) + "\"");
  if (d.winch && !std::isfinite(d.elasticity.EA_N))
    throw ConfigError(
        "plant: drive: \"winch\" needs a finite cable_EA_N (the robot's or the "
        "plant's), got an inextensible cable");
  if (d.winch && !(d.winch_params.reflected_mass_kg() > 0.0))
    throw ConfigError(
        "plant: winch.inertia_kg_m2: the winch drive needs an inertia > 0 kg m^2 "
        "(a massless drum is the drive \"ideal\")");
  return d;
}

}  // namespace cdpr
