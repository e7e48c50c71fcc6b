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
  for (const auto& [name, v] : noise)
    if (!(v >= 0.0) || !std::isfinite(v))
      return fail(std::string("control.") + name + ": expected a finite number >= 0, got " +
                  format_shortest(v));
  if (!sampled && (noise_length_m > 0 || noise_position_m > 0 || noise_rotation_rad > 0 ||
                   encoder_resolution_m > 0))
    return fail(
        "control: measurement noise and quantisation need \"mode\": \"sampled\" (a continuous "
        "controller evaluated at every RK4 stage cannot see a fresh noise sample per stage)");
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

}  // namespace cdpr
