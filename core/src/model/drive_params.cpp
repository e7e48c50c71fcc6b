#include "cdpr/model/drive_params.hpp"

#include <cmath>

#include "cdpr/model/errors.hpp"

namespace cdpr {

std::string check_elasticity(const CableElasticity& e) {
  // +infinity is the inextensible cable; NaN and non-positive values are errors.
  // A finite EA above kMaxCableEA_N is 1e5 times a steel bar of 0.2 m diameter: as a dynamic
  // mode it would need an RK4 step far below 1e-7 s (refused by the plan anyway), and as a
  // quasi-static stretch it is the inextensible cable to rounding (docs/INPUT_LIMITS.md).
  if (!(e.EA_N > 0.0) || (std::isfinite(e.EA_N) && e.EA_N > kMaxCableEA_N))
    return "cable_EA_N: expected an axial stiffness in (0, " + format_shortest(kMaxCableEA_N) +
           "] N, got " + format_shortest(e.EA_N);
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
  // The derived values along the cable: n/r and J (n/r)^2 must be finite and physical, or a
  // drum of 1e-300 m reflects an infinite mass.
  const double k = w.force_per_torque();
  if (!(k <= kMaxWinchForcePerTorque_per_m))
    return "winch.drum_radius_m: gear_ratio / drum_radius_m = " + format_shortest(k) +
           " 1/m (gear ratio " + format_shortest(w.gear_ratio) + ", drum radius " +
           format_shortest(w.drum_radius_m) + " m), expected at most " +
           format_shortest(kMaxWinchForcePerTorque_per_m) + " 1/m";
  if (!(w.reflected_mass_kg() <= kMaxReflectedMass_kg))
    return "winch.inertia_kg_m2: the reflected mass J (n/r)^2 = " +
           format_shortest(w.reflected_mass_kg()) + " kg (inertia " +
           format_shortest(w.inertia_kg_m2) + " kg m^2), expected at most " +
           format_shortest(kMaxReflectedMass_kg) + " kg";
  if (!std::isfinite(w.reflected_viscous_N_s_per_m()) || !std::isfinite(w.reflected_coulomb_N()))
    return "winch.viscous_N_m_s: the friction reflected along the cable is not finite (viscous " +
           format_shortest(w.viscous_N_m_s) + " N m s, Coulomb " + format_shortest(w.coulomb_N_m) +
           " N m)";
  return {};
}

}  // namespace cdpr
