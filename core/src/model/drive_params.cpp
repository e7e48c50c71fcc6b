#include "cdpr/model/drive_params.hpp"

#include <cmath>

#include "cdpr/model/errors.hpp"

namespace cdpr {

std::string check_elasticity(const CableElasticity& e) {
  // +infinity is the inextensible cable; NaN and non-positive values are errors.
  if (!(e.EA_N > 0.0))
    return "cable_EA_N: expected an axial stiffness > 0 N, got " + format_shortest(e.EA_N);
  if (!std::isfinite(e.damping_N_s) || e.damping_N_s < 0.0)
    return "cable_damping_N_s: expected a damping >= 0 N s, got " + format_shortest(e.damping_N_s);
  return {};
}

std::string check_winch(const WinchParams& w) {
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!nonneg(w.inertia_kg_m2))
    return "winch.inertia_kg_m2: expected an inertia >= 0 kg m^2, got " +
           format_shortest(w.inertia_kg_m2);
  if (!pos(w.gear_ratio))
    return "winch.gear_ratio: expected a ratio > 0, got " + format_shortest(w.gear_ratio);
  if (!pos(w.drum_radius_m))
    return "winch.drum_radius_m: expected a radius > 0 m, got " + format_shortest(w.drum_radius_m);
  if (!nonneg(w.viscous_N_m_s))
    return "winch.viscous_N_m_s: expected a friction coefficient >= 0 N m s, got " +
           format_shortest(w.viscous_N_m_s);
  if (!nonneg(w.coulomb_N_m))
    return "winch.coulomb_N_m: expected a friction torque >= 0 N m, got " +
           format_shortest(w.coulomb_N_m);
  if (!(w.torque_limit_N_m > 0.0))  // +infinity: no limit
    return "winch.torque_limit_N_m: expected a torque > 0 N m, got " +
           format_shortest(w.torque_limit_N_m);
  return {};
}

}  // namespace cdpr
