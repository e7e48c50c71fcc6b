#include "cdpr/dynamics/cable_drive.hpp"

#include <algorithm>
#include <cmath>

namespace cdpr {

CableDrives::CableDrives(int num_cables, const DriveModel& model)
    : m_(num_cables),
      model_(model),
      m_w_(model.winch_params.reflected_mass_kg()),
      b_w_(model.winch_params.reflected_viscous_N_s_per_m()),
      f_c_(model.winch_params.reflected_coulomb_N()),
      F_max_(model.winch_params.force_limit_N()) {
  last_l_.setZero(num_cables);
}

void CableDrives::catenary_wrench(const KinematicsData& kin, const VecM& u, const DriveStateVec& z,
                                  Vec6& wrench, VecM& t_A) const {
  const CatenaryParams params{model_.elasticity.EA_N, model_.weight_N_per_m};
  wrench.setZero();
  t_A.resize(m_);
  for (int i = 0; i < m_; ++i) {
    const Vec3 C = kin.exit.col(i);
    const Vec3 B = C + kin.l.col(i);                    // p + E_i
    const double arc = kin.L[i] - kin.l.col(i).norm();  // on the pulley, 0 without one
    CatenaryForces f;
    CatenaryStatus st;
    if (model_.winch) {
      st = catenary_forces(B, C, model_.up, z[i] - arc, params, cat_[static_cast<std::size_t>(i)],
                           f);
    } else if (u[i] > 0.0) {
      st = catenary_forces_for_tension(B, C, model_.up, u[i], params,
                                       cat_[static_cast<std::size_t>(i)], f);
    } else {  // a slack command: the cable hangs with no tension at A, and its length is free
      t_A[i] = 0.0;
      last_l_[i] = kin.L[i];
      continue;
    }
    if (st != CatenaryStatus::Ok) {
      failed_ = true;
      // A finite stand-in for the rest of this stage: the straight cable's tension, or the
      // command when the cable is inextensible.
      double t = u[i];
      if (model_.winch && std::isfinite(model_.elasticity.EA_N))
        t = std::max(0.0, model_.elasticity.EA_N * (kin.L[i] - z[i]) / z[i]);
      f.force_on_platform_N = -t * kin.s.col(i);
      f.t_A_N = t;
      f.l_m = kin.L[i] - arc;
    }
    t_A[i] = f.t_A_N;
    last_l_[i] = f.l_m + arc;
    wrench.head<3>() += f.force_on_platform_N;
    wrench.tail<3>() += kin.E.col(i).cross(f.force_on_platform_N);
  }
  have_last_l_ = true;
}

void CableDrives::tensions(const VecM& L, const VecM& Ldot, const DriveStateVec& z, VecM& t) const {
  const double EA = model_.elasticity.EA_N, c = model_.elasticity.damping_N_s;
  t.resize(m_);
  for (int i = 0; i < m_; ++i) {
    const double l = z[i], ldot = z[m_ + i];
    // A slack cable (L <= l) carries nothing, and its damper cannot push either.
    const double stretch = L[i] - l;
    t[i] = stretch > 0.0 ? std::max(0.0, (EA * stretch + c * (Ldot[i] - ldot)) / l) : 0.0;
  }
}

void CableDrives::motor_forces(const VecM& u, const VecM& lddot_ref, VecM& F) const {
  F.resize(m_);
  for (int i = 0; i < m_; ++i) {
    const double ff = model_.inertia_feedforward ? m_w_ * lddot_ref[i] : 0.0;
    F[i] = std::clamp(u[i] - ff, -F_max_, F_max_);
  }
}

void CableDrives::drum_rates(const VecM& t, const VecM& F, const DriveStateVec& z,
                             DriveStateVec& dz) const {
  dz.resize(2 * m_);
  const double vs = model_.coulomb_smoothing_m_s;
  for (int i = 0; i < m_; ++i) {
    const double ldot = z[m_ + i];
    dz[i] = ldot;
    dz[m_ + i] = (t[i] - F[i] - b_w_ * ldot - f_c_ * std::tanh(ldot / vs)) / m_w_;
  }
}

namespace {
// EA/(EA + t): the unstretched fraction of a cable under tension t >= 0 (1 if inextensible).
double unstretched_fraction(double EA, double t) {
  return std::isfinite(EA) ? EA / (EA + std::max(t, 0.0)) : 1.0;
}
}  // namespace

void CableDrives::sag_initial_lengths(const KinematicsData& kin, const VecM& t,
                                      DriveStateVec& z) const {
  const CatenaryParams params{model_.elasticity.EA_N, model_.weight_N_per_m};
  for (int i = 0; i < m_; ++i) {
    const Vec3 C = kin.exit.col(i);
    const double arc = kin.L[i] - kin.l.col(i).norm();
    CatenaryForces f;
    if (t[i] > 0.0 &&
        catenary_forces_for_tension(C + kin.l.col(i), C, model_.up, t[i], params,
                                    cat_[static_cast<std::size_t>(i)], f) == CatenaryStatus::Ok)
      z[i] = f.l_m + arc;
  }
}

void CableDrives::encoders(const VecM& L, const VecM& Ldot, const VecM& t, const DriveStateVec& z,
                           VecM& l_meas, VecM& ldot_meas) const {
  if (model_.winch) {
    l_meas = z.head(m_);
    ldot_meas = z.tail(m_);
    return;
  }
  l_meas.resize(m_);
  ldot_meas.resize(m_);
  if (model_.sag) {  // the last catenary solves' lengths; before the first, the chords
    if (have_last_l_) l_meas = last_l_;
    return;
  }
  for (int i = 0; i < m_; ++i) {
    const double f = model_.elastic ? unstretched_fraction(model_.elasticity.EA_N, t[i]) : 1.0;
    l_meas[i] = L[i] * f;
    ldot_meas[i] = Ldot[i] * f;
  }
}

void CableDrives::initial_state(const VecM& L, const VecM& Ldot, const VecM& t,
                                DriveStateVec& z) const {
  z.resize(state_size());
  if (!model_.winch) return;
  for (int i = 0; i < m_; ++i) {
    const double f = unstretched_fraction(model_.elasticity.EA_N, t[i]);
    z[i] = L[i] * f;
    z[m_ + i] = Ldot[i] * f;
  }
}

double CableDrives::fastest_rate(const VecM& L, const VecM& inv_mass, double Kpj,
                                 double Kvj) const {
  if (!model_.winch) return 0.0;
  const double EA = model_.elasticity.EA_N, c = model_.elasticity.damping_N_s;
  const double vs = model_.coulomb_smoothing_m_s;
  double rate = 0.0;
  for (int i = 0; i < m_; ++i) {
    // Two masses, the drum m_w and the platform along the cable, on the spring EA/l; the
    // joint loop's K_pj and K_vj act on the drum alone. The dry friction's tanh has slope f_c/v_s.
    const double inv_mu = 1.0 / m_w_ + inv_mass[i];
    const double omega = std::sqrt((EA / L[i]) * inv_mu + Kpj / m_w_);
    const double damp = (c / L[i]) * inv_mu + (b_w_ + f_c_ / vs + Kvj) / m_w_;
    rate = std::max(rate, omega + damp);
  }
  return rate;
}

double CableDrives::spring_energy(const VecM& L, const DriveStateVec& z) const {
  if (!model_.winch) return 0.0;
  double e = 0.0;
  for (int i = 0; i < m_; ++i) {
    const double s = std::max(0.0, L[i] - z[i]);
    e += model_.elasticity.EA_N * s * s / (2.0 * z[i]);
  }
  return e;
}

double CableDrives::drum_kinetic_energy(const DriveStateVec& z) const {
  if (!model_.winch) return 0.0;
  return 0.5 * m_w_ * z.tail(m_).squaredNorm();
}

double CableDrives::power_out(const VecM& L, const VecM& Ldot, const VecM& F,
                              const DriveStateVec& z) const {
  if (!model_.winch) return 0.0;
  VecM t;
  tensions(L, Ldot, z, t);
  const double EA = model_.elasticity.EA_N, vs = model_.coulomb_smoothing_m_s;
  double p = 0.0;
  for (int i = 0; i < m_; ++i) {
    const double l = z[i], ldot = z[m_ + i];
    const double ts = EA * std::max(0.0, L[i] - l) / l;  // the spring's share of t
    // d/dt of the stored energy is t_s (Ldot - ldot) - t_s^2 ldot/(2 EA) (dV/dl of
    // EA (L - l)^2/(2 l)); the rest of t, the damper, dissipates (t - t_s)(Ldot - ldot).
    p += (t[i] - ts) * (Ldot[i] - ldot) + F[i] * ldot + b_w_ * ldot * ldot +
         f_c_ * ldot * std::tanh(ldot / vs) + ts * ts * ldot / (2.0 * EA);
  }
  return p;
}

}  // namespace cdpr
