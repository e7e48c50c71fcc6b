// Cable elasticity and winch parameters of a robot (docs/MODEL.md §Elastic cables and winches).
//
// A winch is a motor, a gearbox of ratio n (motor turns per drum turn) and a drum of radius r
// that pays the cable out. In the cable's own coordinate, the unstretched length l paid out,
// the motor's inertia J, viscous friction b and Coulomb friction tau_c at the motor shaft act as
// a mass J (n/r)^2, a damper b (n/r)^2 and a dry friction force tau_c n/r, and a motor torque
// tau pulls the cable in with the force tau n/r.
#pragma once

#include <limits>
#include <string>

namespace cdpr {

/// Limits of docs/INPUT_LIMITS.md: the largest finite cable EA, winch n/r and reflected mass.
inline constexpr double kMaxCableEA_N = 1e16;
inline constexpr double kMaxWinchForcePerTorque_per_m = 1e6;
inline constexpr double kMaxReflectedMass_kg = 1e6;

struct WinchParams {
  double inertia_kg_m2 = 0.0;   ///< J >= 0, motor and drum, at the motor shaft
  double gear_ratio = 1.0;      ///< n > 0, motor turns per drum turn
  double drum_radius_m = 0.05;  ///< r > 0
  double viscous_N_m_s = 0.0;   ///< b >= 0, at the motor shaft (N m s/rad)
  double coulomb_N_m = 0.0;     ///< tau_c >= 0, at the motor shaft
  double torque_limit_N_m = std::numeric_limits<double>::infinity();  ///< > 0, motor torque

  double force_per_torque() const { return gear_ratio / drum_radius_m; }  ///< n/r (1/m)
  /// J (n/r)^2: the drum and motor inertia seen along the cable (kg).
  double reflected_mass_kg() const {
    const double k = force_per_torque();
    return inertia_kg_m2 * k * k;
  }
  double reflected_viscous_N_s_per_m() const {
    const double k = force_per_torque();
    return viscous_N_m_s * k * k;
  }
  double reflected_coulomb_N() const { return coulomb_N_m * force_per_torque(); }
  double force_limit_N() const { return torque_limit_N_m * force_per_torque(); }
};

/// Axial properties of the cables (the same for every cable of a robot).
struct CableElasticity {
  /// Axial stiffness E A (N): the tension is EA (L - l)/l for a cable of unstretched length l
  /// stretched to L. Infinity: inextensible.
  double EA_N = std::numeric_limits<double>::infinity();
  /// Kelvin-Voigt damping eta A (N s): adds eta A (Ldot - ldot)/l, the strain rate times eta A.
  double damping_N_s = 0.0;
};

/// Empty if `e` is usable, else "<field>: <what was expected, what was given>", the field named
/// as in a robot file (cable_EA_N, cable_damping_N_s).
std::string check_elasticity(const CableElasticity& e);
/// The same for a winch, the field named winch.<name>.
std::string check_winch(const WinchParams& w);

}  // namespace cdpr
