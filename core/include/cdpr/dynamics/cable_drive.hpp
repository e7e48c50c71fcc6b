// Elastic cables and winch drives (docs/MODEL.md §Elastic cables and winches).
//
// Per cable i, L the geometric length (inverse kinematics of the true robot), l the unstretched
// length the winch has paid out:
//   tension   t = max(0, EA (L - l)/l + c (Ldot - ldot)/l)          (Kelvin-Voigt)
//   drum      m_w lddot = t - F - b_w ldot - f_c tanh(ldot / v_s)   (winch drive only)
//   motor     F = clamp(u - m_w lddot_ref, -F_max, F_max)           (tension command u)
// m_w = J (n/r)^2, b_w = b (n/r)^2, f_c = tau_c n/r, F_max = tau_max n/r (WinchParams). The
// encoders count drum turns: they measure l and ldot, not L. With the ideal drive the cable holds
// t = u and l is its quasi-static unstretched length L EA/(EA + t).
#pragma once

#include <array>
#include <string>

#include "cdpr/dynamics/catenary.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/drive_params.hpp"
#include "cdpr/model/types.hpp"

namespace cdpr {

/// The drum states [l (m); ldot (m)]: empty with the ideal drive. Never heap-allocated.
using DriveStateVec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 2 * kMaxCables, 1>;

/// The resolved drive of a run: the same for every cable.
struct DriveModel {
  bool elastic = false;  ///< the cable model stretches (else the cable is inextensible)
  bool winch = false;    ///< winch dynamics (needs elastic)
  CableElasticity elasticity;
  WinchParams winch_params;
  bool inertia_feedforward = true;
  double coulomb_smoothing_m_s = 1e-3;
  /// Sag (cable model "catenary"): the cables hang as elastic catenaries of weight w per metre
  /// under gravity along -up.
  bool sag = false;
  double weight_N_per_m = 0.0;
  Vec3 up = Vec3::UnitZ();
};

class CableDrives {
 public:
  CableDrives(int num_cables, const DriveModel& model);
  const DriveModel& model() const { return model_; }
  int num_cables() const { return m_; }
  /// 2 m with winch dynamics, else 0.
  int state_size() const { return model_.winch ? 2 * m_ : 0; }
  /// Whether the drive changes anything against rigid cables held at the commanded tension.
  bool active() const { return model_.elastic; }
  /// Whether the platform needs the drive's own derivative (winch states or sag).
  bool own_plant() const { return model_.winch || model_.sag; }

  /// Sag: the platform wrench about its origin (world frame) of every cable's catenary end
  /// force, and t_A, the tension at each frame end (what the drum holds). The catenary spans the
  /// free segment from the exit point C_i (pulley or frame anchor) to B_i; the cable on a pulley
  /// arc counts as inextensible, so the free unstretched length is l - (L - |C_i B_i|). Winch:
  /// l from z; ideal drive: t_A = u. Each cable is warm-started from its last solve. A cable
  /// without an equilibrium gets the straight cable's force and sets failed().
  void catenary_wrench(const KinematicsData& kin, const VecM& u, const DriveStateVec& z,
                       Vec6& wrench, VecM& t_A) const;
  /// Sag on winches: the drums' lengths l at which each catenary holds t at its frame end (the
  /// rates in z are kept).
  void sag_initial_lengths(const KinematicsData& kin, const VecM& t, DriveStateVec& z) const;
  /// Some catenary had no equilibrium since construction (the run is then stopped).
  bool failed() const { return failed_; }

  /// Cable tensions from the geometric lengths and rates and the drum state (winch drive).
  void tensions(const VecM& L, const VecM& Ldot, const DriveStateVec& z, VecM& t) const;
  /// Motor pull on each cable for the tension command u and the reference's cable acceleration.
  void motor_forces(const VecM& u, const VecM& lddot_ref, VecM& F) const;
  /// dz = [ldot; lddot] of the drums under cable tensions t and motor forces F.
  void drum_rates(const VecM& t, const VecM& F, const DriveStateVec& z, DriveStateVec& dz) const;
  /// What the encoders read: the drum state (winch), or the quasi-static unstretched length
  /// under the tensions t (ideal drive), or L itself (inextensible).
  void encoders(const VecM& L, const VecM& Ldot, const VecM& t, const DriveStateVec& z,
                VecM& l_meas, VecM& ldot_meas) const;
  /// The drum state at rest on the cable tensions t: l = L EA/(EA + t), ldot = Ldot EA/(EA + t).
  void initial_state(const VecM& L, const VecM& Ldot, const VecM& t, DriveStateVec& z) const;

  /// The fastest rate (1/s) of the cable-drum modes: per cable, the spring EA/l (plus the joint
  /// stiffness K_pj a controller closes through the motor) between the drum mass m_w and the
  /// platform's inverse mass along the cable (inv_mass_i = (J M^-1 J^T)_ii), plus the damping
  /// rates. RK4 needs h times it below 2.8; the simulator takes h <= 1 / rate. 0: no drive state.
  double fastest_rate(const VecM& L, const VecM& inv_mass, double Kpj, double Kvj) const;

  /// Energy stored in the springs, sum EA max(0, L - l)^2 / (2 l), and the drums' kinetic
  /// energy, sum m_w ldot^2 / 2 (J).
  double spring_energy(const VecM& L, const DriveStateVec& z) const;
  double drum_kinetic_energy(const DriveStateVec& z) const;
  /// The power the drive takes out of the mechanical system (W): Kelvin-Voigt and drum friction
  /// dissipation, the motors' work F ldot, and the strain energy that leaves the free span with
  /// the cable wound onto or paid off the drum, t_s^2 ldot / (2 EA) (docs/MODEL.md).
  double power_out(const VecM& L, const VecM& Ldot, const VecM& F, const DriveStateVec& z) const;

 private:
  int m_;
  DriveModel model_;
  double m_w_, b_w_, f_c_, F_max_;
  // Sag: per-cable warm starts and the last unstretched lengths (the ideal drive's encoders).
  mutable std::array<CatenaryState, kMaxCables> cat_{};
  mutable VecM last_l_;
  mutable bool have_last_l_ = false;
  mutable bool failed_ = false;
};

}  // namespace cdpr
