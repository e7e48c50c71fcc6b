// The sampled loop (docs/MODEL.md §Simulator): a digital controller at rate_hz with zero-order
// hold, measurement noise, encoder quantisation, the pose estimator's sample and a delay line.
#include <algorithm>
#include <cmath>

#include "cdpr/model/so3.hpp"
#include "measure.hpp"
#include "simulator_run.hpp"

namespace cdpr::detail {

void SimRun::take_sample(double t) {
  if (sampled_k == k) return;  // measurement() took it already
  sampled_k = k;
  const PlantState s = unpack(x);
  measure_exact(truth, s, kin_meas, y);
  read_encoders(z);
  if (o.noise_position_m > 0)
    for (int a = 0; a < 3; ++a) y.pose.p_world[a] += o.noise_position_m * gauss(rng);
  if (o.noise_rotation_rad > 0) {
    const Vec3 dphi(gauss(rng), gauss(rng), gauss(rng));
    y.pose.R_world_platform = exp_so3(o.noise_rotation_rad * dphi) * y.pose.R_world_platform;
  }
  for (int i = 0; i < m; ++i) {
    if (o.noise_length_m > 0) y.L[i] += o.noise_length_m * gauss(rng);
    if (o.encoder_resolution_m > 0)
      y.L[i] = o.encoder_resolution_m * std::round(y.L[i] / o.encoder_resolution_m);
  }
  if (estimate) {
    // Elastic cables: the encoders count the unstretched length, so forward kinematics on them
    // is biased by the stretch (with a 2e5 N rope under 50 N, 0.4 mm a metre). With the joint
    // loop's stretch compensation set, the estimator compensates the same way, with the tensions
    // applied over the last period: l (1 + t/EA) (docs/MODEL.md §State estimation).
    const double EA = plan.cfg.stretch_compensation_EA_N;
    if (drives.active() && EA > 0.0) {
      fk_lengths = y.L.cwiseProduct((1.0 + applied.cwiseMax(0.0).array() / EA).matrix());
      estimator.sample(y, fk_lengths, s.pose());
    } else {
      estimator.sample(y, s.pose());
    }
  }
  const std::size_t slots = ring.size();
  ring[static_cast<std::size_t>(sample_index) % slots] = y;
  const long shown = std::max(0L, sample_index - delay);  // before d samples: the first
  seen = &ring[static_cast<std::size_t>(shown) % slots];
  ++sample_index;
  update_feedforward(t);
}

void SimRun::sampled_command(double t) {
  take_sample(t);
  first = external ? external_out : ctrl->compute(*seen, refs.at(t));
  held = first.tensions_N;
  apply(held);
}

// The plant under the held command (also the host's command in continuous control).
void SimRun::sampled_rhs(double t, const StateVec& xs, const DriveStateVec& zs, StateVec& dx,
                         DriveStateVec& dz) {
  if (drives.own_plant()) {
    drive_rhs(t, xs, zs, dx, dz, false, capture);
    return;
  }
  dz.resize(0);
  plant.derivative(xs, applied, dist->at(t), dyn, dx);
}

}  // namespace cdpr::detail
