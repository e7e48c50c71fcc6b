// The Simulator object (cdpr/sim/simulator.hpp): construction, reset, stepping, the parts of the
// loop that the sampled and the continuous loop share, and the end of a run.
#include "cdpr/sim/simulator.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "cdpr/model/errors.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/simulation.hpp"
#include "measure.hpp"
#include "simulator_run.hpp"

namespace cdpr {

const char* to_string(StepStatus s) {
  switch (s) {
    case StepStatus::Running:
      return "running";
    case StepStatus::Finished:
      return "finished";
    case StepStatus::Diverged:
      return "diverged";
    case StepStatus::Cancelled:
      return "cancelled";
  }
  return "?";
}

namespace detail {

SimRun::SimRun(const Scenario& scenario, const SimPlan& p)
    : sc(scenario),
      plan(p),
      truth(*sc.plant_robot),
      o(sc.sim),
      m(truth.num_cables()),
      drives(m, p.drive),
      winch(drives.state_size() > 0),
      estimate(o.estimator == EstimatorKind::ForwardKinematics),
      plant(truth, sc.plant.cables),
      ctrl(make_controller(*sc.controller_robot, p.cfg)),
      dist(make_disturbance(sc.plant.disturbance)),
      dyn(truth),
      kin_meas(truth),
      kin_ff(*sc.controller_robot),
      estimator(*sc.controller_robot, o),
      delay(o.sampled ? o.delay_samples : 0),
      refs(*sc.trajectory),
      rng(o.seed),
      rec(sc, p, drives.own_plant(), r),
      tail(p.t_end_s, r.stability),
      wall0(std::chrono::steady_clock::now()),
      progress(o.progress ? std::make_unique<Progress>("simulate") : nullptr) {
  r.spectral_radius = plan.spectral_radius;
  r.linear_analysis_untrusted = plan.linear_analysis_untrusted;
  r.linear_analysis_notes = plan.linear_analysis_notes;
  y.L.setZero(m);
  y.Ldot.setZero(m);
  // The pose estimator (docs/MODEL.md §State estimation) on the controller's model. In
  // continuous control the controller sees y_est, while y keeps the plant's exact state, which
  // the plant derivative reuses.
  y_est = y;
  // Sampled control with a delay of d samples: a ring of the last d + 1 measurements.
  ring.assign(static_cast<std::size_t>(delay + 1), y);
  // Initial state: the reference at t = 0, offset by the given pose error.
  ref_start = refs.at(0.0);
  estimator.reset(ref_start);
  PlantState s0;
  s0.p_world = ref_start.pose.p_world + o.offset_position_m;
  s0.q_world_platform = Quat(exp_so3(o.offset_rotation_rad) * ref_start.pose.R_world_platform);
  s0.v_world = ref_start.twist.head<3>();
  s0.w_world = ref_start.twist.tail<3>();
  x = pack(s0);
  // The drives: the drum state z (empty with the ideal drive), the cable tensions, the motor
  // forces and the reference's cable acceleration the winch feeds forward.
  z.resize(drives.state_size());
  for (VecM* v : {&held, &applied, &cable_tension, &motor_force, &lddot_ref, &tension_at_start,
                  &L_true, &Ldot_true, &fk_lengths})
    v->setZero(m);
  first.tensions_N.setZero(m);  // commanded_tensions() before the first step
  external_out.tensions_N.setZero(m);
  external_out.td_tensions_N.setZero(m);
  // Continuous control measures with dyn.kin, which the plant derivative then reuses, and so
  // does the controller when its model is the plant's (one inverse kinematics per stage).
  if (!o.sampled) {
    y.kinematics = &dyn.kin;
    y.kinematics_model = &truth;
  }
  if (drives.active()) prestretch();
}

void SimRun::read_encoders(const DriveStateVec& zs) {
  if (drives.active()) drives.encoders(y.L, y.Ldot, applied, zs, y.L, y.Ldot);
}

// lddot_ref at t: the second central difference (step 1e-4 s, error ~1e-8 relative) of the
// controller model's cable lengths along the reference; what a drive computes from its
// trajectory generator.
void SimRun::update_feedforward(double t) {
  if (!winch || !drives.model().inertia_feedforward) return;
  constexpr double kDelta = 1e-4;
  const RobotModel& model = *sc.controller_robot;
  VecM Lm(m), Lp(m);
  sc.trajectory->evaluate(t - kDelta, ref_ff);
  inverse_kinematics(model, ref_ff.pose, kin_ff);
  Lm = kin_ff.L;
  sc.trajectory->evaluate(t + kDelta, ref_ff);
  inverse_kinematics(model, ref_ff.pose, kin_ff);
  Lp = kin_ff.L;
  inverse_kinematics(model, refs.at(t).pose, kin_ff);
  lddot_ref = (Lp - 2.0 * kin_ff.L + Lm) / (kDelta * kDelta);
}

void SimRun::apply(const VecM& cmd) {
  applied = cmd;
  if (sc.plant.slack_cables) applied = applied.cwiseMax(0.0);
}

// Elastic cables start stretched by the distributed tensions of a first command, measured as if
// they were not (one extra controller call at t = 0): the drums at rest relative to the cables,
// and a stretch-compensated joint loop at equilibrium (its t_j is then 0).
void SimRun::prestretch() {
  if (winch) {
    const PlantState s = unpack(x);
    inverse_kinematics(truth, s.pose(), kin_meas);
    z << kin_meas.L, kin_meas.J * s.twist();
  }
  const ControlOutput& probe = command_at(0.0, x, z);
  apply(probe.td_tensions_N.size() == m ? probe.td_tensions_N : probe.tensions_N);
  if (winch) drives.initial_state(L_true, Ldot_true, applied, z);
  if (winch && drives.model().sag) drives.sag_initial_lengths(dyn.kin, applied, z);
  estimator.reset(ref_start);  // the run's statistics and warm start begin at k = 0
}

bool SimRun::iterate() {
  const double t = static_cast<double>(k) * plan.h_s;
  StateVec x_prev;
  integrate(t, x_prev);
  return finish_iteration(t, x_prev);
}

void SimRun::integrate(double t, StateVec& x_prev) {
  // The command at the step start: sampled control takes a new (noisy) sample here; the
  // host's command holds over the step in either mode.
  if (o.sampled) {
    if (k % plan.steps_per_sample == 0) sampled_command(t);
  } else if (external) {
    first = external_out;
    apply(first.tensions_N);
  }
  x_prev = x;
  if (k < plan.n_steps) {
    capture = true;
    if (o.sampled || external)
      rk4_step(x, z, t, plan.h_s,
               [this](double ts, const StateVec& xs, const DriveStateVec& zs, StateVec& dx,
                      DriveStateVec& dz) { sampled_rhs(ts, xs, zs, dx, dz); });
    else
      rk4_step(x, z, t, plan.h_s,
               [this](double ts, const StateVec& xs, const DriveStateVec& zs, StateVec& dx,
                      DriveStateVec& dz) { continuous_rhs(ts, xs, zs, dx, dz); });
  } else if (!o.sampled && !external) {
    first = command_at(t, x_prev, z);
  }
}

namespace {

// A pose as 6 free coordinates about `about`, and back.
void pose_coords(const Pose& p, const Pose& about, double* d) {
  Vec3::Map(d) = p.p_world - about.p_world;
  Vec3::Map(d + 3) = log_so3(p.R_world_platform * about.R_world_platform.transpose());
}
Pose pose_from(const Pose& about, const double* d) {
  Pose p;
  p.p_world = about.p_world + Eigen::Map<const Vec3>(d);
  p.R_world_platform = exp_so3(Eigen::Map<const Vec3>(d + 3)) * about.R_world_platform;
  return p;
}

// The ring slot of the sample taken j + 1 samples before `next` (a non-negative modulo: after
// prime_for_analysis() fewer samples than slots have been taken).
std::size_t pending_slot(long next, int j, long slots) {
  return static_cast<std::size_t>(((next - 1 - j) % slots + slots) % slots);
}

}  // namespace

bool SimRun::controller_exposed() const {
  return ctrl->state_interface() == Controller::StateInterface::Exposed;
}

std::vector<std::pair<std::string, int>> SimRun::loop_state_blocks() const {
  std::vector<std::pair<std::string, int>> b{{"plant", 12}};
  if (z.size() > 0) b.emplace_back("drums", static_cast<int>(z.size()));
  if (drives.active()) b.emplace_back("stretch tensions", m);
  if (estimate) b.emplace_back("estimator", PoseEstimator::kLoopStates);
  for (int j = 0; j < delay; ++j)
    b.emplace_back("pending sample " + std::to_string(j + 1), 12 + 2 * m);
  if (controller_exposed() && ctrl->loop_state_size() > 0)
    b.emplace_back("controller", ctrl->loop_state_size());
  return b;
}

int SimRun::loop_state_size() const {
  return 12 + static_cast<int>(z.size()) + (drives.active() ? m : 0) +
         (estimate ? PoseEstimator::kLoopStates : 0) + delay * (12 + 2 * m) +
         (controller_exposed() ? ctrl->loop_state_size() : 0);
}

void SimRun::save_loop_state(const Pose& about, double* d) const {
  const PlantState s = unpack(x);
  pose_coords(s.pose(), about, d);
  Vec6::Map(d + 6) = s.twist();
  d += 12;
  for (Eigen::Index i = 0; i < z.size(); ++i) *d++ = z[i];
  if (drives.active())
    for (int i = 0; i < m; ++i) *d++ = applied[i];
  if (estimate) {
    estimator.save_loop_state(about, d);
    d += PoseEstimator::kLoopStates;
  }
  const long slots = static_cast<long>(ring.size());
  for (int j = 0; j < delay; ++j) {  // sample_index - 1 - j: the newest first
    const Measurement& s_j = ring[pending_slot(sample_index, j, slots)];
    pose_coords(s_j.pose, about, d);
    Vec6::Map(d + 6) = s_j.twist;
    Eigen::VectorXd::Map(d + 12, m) = s_j.L;
    Eigen::VectorXd::Map(d + 12 + m, m) = s_j.Ldot;
    d += 12 + 2 * m;
  }
  if (controller_exposed()) ctrl->save_loop_state(d);
}

void SimRun::load_loop_state(const Pose& about, const double* d) {
  PlantState s;
  const Pose p = pose_from(about, d);
  s.p_world = p.p_world;
  s.q_world_platform = Quat(p.R_world_platform);
  s.v_world = Eigen::Map<const Vec3>(d + 6);
  s.w_world = Eigen::Map<const Vec3>(d + 9);
  x = pack(s);
  d += 12;
  for (Eigen::Index i = 0; i < z.size(); ++i) z[i] = *d++;
  if (drives.active())
    for (int i = 0; i < m; ++i) applied[i] = *d++;
  if (estimate) {
    estimator.load_loop_state(about, d);
    d += PoseEstimator::kLoopStates;
  }
  // The next sample is index `delay` (its slot is the oldest pending one's, which it replaces
  // after that one is shown), k the first step of the second period.
  sample_index = delay;
  const long slots = static_cast<long>(ring.size());
  for (int j = 0; j < delay; ++j) {
    Measurement& s_j = ring[pending_slot(sample_index, j, slots)];
    s_j.pose = pose_from(about, d);
    s_j.twist = Eigen::Map<const Vec6>(d + 6);
    s_j.L = Eigen::Map<const Eigen::VectorXd>(d + 12, m);
    s_j.Ldot = Eigen::Map<const Eigen::VectorXd>(d + 12 + m, m);
    d += 12 + 2 * m;
  }
  k = plan.steps_per_sample;
  sampled_k = -1;
  status = StepStatus::Running;
  ctrl->reset();
  if (controller_exposed()) ctrl->load_loop_state(d);
  ctrl->set_clock(static_cast<double>(k) * plan.h_s - 1.0 / o.rate_hz);
}

void SimRun::prime_for_analysis() {
  take_sample(0.0);
  first = ctrl->compute(*seen, refs.at(0.0));
  held = first.tensions_N;
  apply(held);
  for (Measurement& s : ring) s = y;
  sample_index = delay;  // as load_loop_state() leaves it
}

void SimRun::period_map() {
  StateVec x_prev;
  for (int i = 0; i < plan.steps_per_sample; ++i, ++k)
    integrate(static_cast<double>(k) * plan.h_s, x_prev);
}

bool SimRun::finish_iteration(double t, const StateVec& x_prev) {
  const Vec6 e = rec.record(k, t, x_prev, refs.at(t), first, tension_at_start, kin_meas);
  const double ep = e.head<3>().norm(), er = e.tail<3>().norm();
  if (!o.sampled || k % plan.steps_per_sample == 0) tail.sample(t, e, first);
  DivergenceReason why = DivergenceReason::None;
  if (drives.failed()) {  // a sagging cable without equilibrium: no physics to go on with
    why = DivergenceReason::NoCableEquilibrium;
  } else if (!x_prev.allFinite() || !std::isfinite(ep) || !std::isfinite(er) ||
             ep > o.diverge_position_m || er > o.diverge_rotation_rad) {
    why = !x_prev.allFinite() || !std::isfinite(ep) ? DivergenceReason::NonFiniteState
          : ep > o.diverge_position_m               ? DivergenceReason::PositionBound
                                                    : DivergenceReason::RotationBound;
  }
  if (why != DivergenceReason::None) {
    r.status = RunStatus::Diverged;
    r.t_diverged_s = t;
    r.diverged_reason = why;
    status = StepStatus::Diverged;
    return false;
  }
  if (progress && (k & 1023) == 0) {
    char detail[96];
    std::snprintf(detail, sizeof detail, "(t = %.3f s of %.3f s)", t, plan.t_end_s);
    progress->update(static_cast<double>(k) / static_cast<double>(plan.n_steps), detail);
  }
  ++k;
  if (k > plan.n_steps) {
    status = StepStatus::Finished;
    return false;
  }
  return true;
}

void SimRun::finalise() {
  r.steps = std::min(k, plan.n_steps);
  rec.finish(r.steps);
  r.plant_step_s = plan.h_s;
  r.substeps_per_sample = plan.steps_per_sample;
  r.gain_scale = plan.cfg.gain_scale;
  if (estimate) r.estimator = estimator.stats();
  if (plan.cfg.tension_distribution == "rate_limited")
    r.metrics.td_rate_limit_dropped = ctrl->tension_rate_limit_drops();
  tail.classify(r.status == RunStatus::Diverged, to_string(r.diverged_reason));
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  finalised = status != StepStatus::Running;
}

}  // namespace detail

struct Simulator::Impl {
  Scenario scenario;
  detail::SimPlan plan;
  std::unique_ptr<detail::SimRun> run;
  /// The end of the run was printed (progress) and the result finalised.
  void end() {
    if (run->finalised) return;
    if (run->progress)  // where the run ended: a diverged one short of 100 %
      run->progress->finish("", static_cast<double>(std::min(run->k, run->plan.n_steps)) /
                                    static_cast<double>(std::max(1L, run->plan.n_steps)));
    run->finalise();
  }
};

Simulator::Simulator(const Scenario& scenario) : impl_(std::make_unique<Impl>()) {
  impl_->scenario = scenario;
  impl_->plan = detail::plan_simulation(impl_->scenario);
  reset();
  // A law with discrete-time parts (an observer) must be stable at the period it is called
  // with: the control period, or in continuous control the RK4 half step.
  const SimOptions& o = impl_->scenario.sim;
  const double period = o.sampled ? 1.0 / o.rate_hz : 0.5 * impl_->plan.h_s;
  std::string why;
  if (!impl_->run->ctrl->check_period(period, &why)) throw ConfigError("controller: " + why);
}

Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

void Simulator::reset() {
  impl_->run.reset();
  impl_->run = std::make_unique<detail::SimRun>(impl_->scenario, impl_->plan);
}

StepStatus Simulator::step() {
  detail::SimRun& R = *impl_->run;
  if (R.status != StepStatus::Running) return R.status;
  const long per_step = R.o.sampled ? R.plan.steps_per_sample : 1;
  // The plant steps up to the next sample index (or the end); the record of the end time
  // (k = n_steps, no integration) belongs to the last step.
  bool go = R.iterate();
  while (go && R.k % per_step != 0) go = R.iterate();
  if (go && R.k == R.plan.n_steps) go = R.iterate();
  if (!go) impl_->end();
  return R.status;
}

StepStatus Simulator::run(const std::atomic<bool>* cancel) {
  while (step() == StepStatus::Running) {
    if (cancel && cancel->load(std::memory_order_relaxed)) {
      impl_->run->status = StepStatus::Cancelled;
      impl_->end();
      break;
    }
  }
  return impl_->run->status;
}

StepStatus Simulator::status() const { return impl_->run->status; }

const SimResult& Simulator::result() {
  detail::SimRun& R = *impl_->run;
  if (R.status == StepStatus::Running)
    R.finalise();  // a snapshot; sampling goes on at the next step
  else
    impl_->end();
  return R.r;
}

SimResult Simulator::take_result() {
  result();
  return std::move(impl_->run->r);
}

double Simulator::time_s() const {
  const detail::SimRun& R = *impl_->run;
  return static_cast<double>(std::min(R.k, R.plan.n_steps)) * R.plan.h_s;
}
double Simulator::end_time_s() const { return impl_->plan.t_end_s; }
double Simulator::plant_step_s() const { return impl_->plan.h_s; }
double Simulator::control_period_s() const {
  return impl_->scenario.sim.sampled ? impl_->plan.h_s * impl_->plan.steps_per_sample
                                     : impl_->plan.h_s;
}
long Simulator::plant_steps() const { return std::min(impl_->run->k, impl_->plan.n_steps); }

PlantState Simulator::state() const { return unpack(impl_->run->x); }
const Reference& Simulator::reference() { return impl_->run->refs.at(time_s()); }

const Measurement& Simulator::measurement() {
  detail::SimRun& R = *impl_->run;
  if (!R.o.sampled) return R.measure_continuous(R.x, R.z);
  if (R.k % R.plan.steps_per_sample == 0 && R.k <= R.plan.n_steps) R.take_sample(time_s());
  return R.seen ? *R.seen : R.y;
}

const VecM& Simulator::commanded_tensions() const { return impl_->run->first.tensions_N; }
const VecM& Simulator::applied_tensions() const {
  const detail::SimRun& R = *impl_->run;
  return R.drives.own_plant() ? R.tension_at_start : R.applied;
}

void Simulator::set_command(const VecM& tensions_N) {
  detail::SimRun& R = *impl_->run;
  if (tensions_N.size() != R.m)
    throw std::invalid_argument("set_command: expected " + std::to_string(R.m) + " tensions, got " +
                                std::to_string(tensions_N.size()));
  if (!tensions_N.allFinite())
    throw std::invalid_argument("set_command: every tension must be finite");
  R.external = true;
  R.external_out.tensions_N = tensions_N;
  R.external_out.td_tensions_N = tensions_N;
  R.external_out.flags = 0;
}
void Simulator::use_internal_controller() { impl_->run->external = false; }
bool Simulator::external_control() const { return impl_->run->external; }

const Controller& Simulator::controller() const { return *impl_->run->ctrl; }
const Scenario& Simulator::scenario() const { return impl_->scenario; }

SimResult simulate(const Scenario& scenario) {
  Simulator sim(scenario);
  sim.run();
  return sim.take_result();
}

}  // namespace cdpr
