#include "cdpr/sim/preflight.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/stability.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "cdpr/workspace/workspace.hpp"

namespace cdpr {
namespace {

// One pose: the exact distribution of F within the bounds, and the length ranges. Returns false
// and fills the worst cable of `out` on failure; `slack` gets the tension slack (m <= 10).
bool check_wrench(const RobotModel& robot, const KinematicsData& kin, const Vec6& F, PathCheck& out,
                  double* slack) {
  const int m = robot.num_cables();
  const VecM& L = kin.L;
  const VecM& lmin = robot.length_min_m();
  const VecM& lmax = robot.length_max_m();
  for (int i = 0; i < m; ++i) {
    if (L(i) < lmin(i) || L(i) > lmax(i)) {
      out.feasible = false;
      out.cable = i;
      out.length = true;
      out.value = L(i);
      out.bound = L(i) < lmin(i) ? lmin(i) : lmax(i);
      return false;
    }
  }
  const Mat6M W = structure_matrix(kin);
  VecM t;
  const TdResult r = tension_method("exact").solve(W, F, robot.tension_bounds(), t);
  if (td_success(r.status)) {
    if (slack && m <= 10) *slack = tension_slack(W, F, robot.tension_bounds());
    return true;
  }
  out.feasible = false;
  out.length = false;
  const TensionBounds& b = robot.tension_bounds();
  double worst = -1.0;
  for (int i = 0; i < static_cast<int>(t.size()); ++i) {
    const double v = std::max(b.lo(i) - t(i), t(i) - b.hi(i));
    if (v > worst) {
      worst = v;
      out.cable = i;
      out.value = t(i);
      out.bound = t(i) < b.lo(i) ? b.lo(i) : b.hi(i);
    }
  }
  if (r.status == TdStatus::Degenerate || r.status == TdStatus::InvalidInput) out.cable = -1;
  return false;
}

}  // namespace

std::string PathCheck::message() const {
  if (feasible) return "";
  char buf[320];
  const Vec3& p = pose.p_world;
  int n = std::snprintf(buf, sizeof buf,
                        "leaves the feasible workspace at t = %.2f s, p = (%.2f, %.2f, %.2f) m",
                        t_s, p.x(), p.y(), p.z());
  if (cable < 0)
    std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n),
                  ": the structure matrix is singular");
  else if (length)
    std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n),
                  ": cable %d (cables[%d]) would be %.3g m long, %s its %.3g m", cable + 1, cable,
                  value, value < bound ? "below the minimum" : "above the maximum", bound);
  else
    std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n),
                  ": cable %d (cables[%d]) would need %.1f N (bounds %s %.4g N)", cable + 1, cable,
                  value, value < bound ? "min" : "max", bound);
  return buf;
}

PathCheck check_path(const RobotModel& robot, const CableOptions& cables, const Trajectory& traj,
                     double t_end_s, double rate_hz) {
  std::vector<double> times;
  // At most kPreflightMaxSamples samples: a very long path is sampled more sparsely.
  if (t_end_s * rate_hz > kPreflightMaxSamples) rate_hz = kPreflightMaxSamples / t_end_s;
  const double dt = 1.0 / rate_hz;
  const long n = static_cast<long>(std::floor(t_end_s * rate_hz + 1e-9));
  times.reserve(static_cast<std::size_t>(n) + 2);
  for (long k = 0; k <= n; ++k) times.push_back(static_cast<double>(k) * dt);
  times.push_back(t_end_s);
  const std::vector<double> waypoints = traj.waypoint_times_s();
  const std::size_t stride = waypoints.size() / static_cast<std::size_t>(kPreflightMaxSamples) + 1;
  for (std::size_t i = 0; i < waypoints.size(); i += stride)
    if (waypoints[i] >= 0.0 && waypoints[i] <= t_end_s) times.push_back(waypoints[i]);
  times.push_back(std::min(traj.duration_s(), t_end_s));
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());

  PathCheck out;
  out.min_slack_N = std::numeric_limits<double>::infinity();
  DynamicsData d(robot);
  Reference ref, ref0;
  traj.evaluate(0.0, ref0);
  for (double t : times) {
    traj.evaluate(t, ref);
    ++out.samples;
    out.max_excursion_m =
        std::max(out.max_excursion_m, (ref.pose.p_world - ref0.pose.p_world).norm());
    if (!out.feasible) continue;
    compute_dynamics(robot, cables, ref.pose, ref.twist, d);
    const Vec6 F = inverse_dynamics(d, ref.accel);
    double slack = out.min_slack_N;
    if (!check_wrench(robot, d.kin, F, out, &slack)) {
      out.t_s = t;
      out.pose = ref.pose;
    } else {
      out.min_slack_N = std::min(out.min_slack_N, slack);
    }
  }
  return out;
}

PathCheck check_rest_pose(const RobotModel& robot, const Pose& pose) {
  PathCheck out;
  out.samples = 1;
  KinematicsData kin(robot);
  inverse_kinematics(robot, pose, kin);
  double slack = 0.0;
  if (!check_wrench(robot, kin, robot.gravity_wrench(pose.R_world_platform), out, &slack))
    out.pose = pose;
  else
    out.min_slack_N = slack;
  return out;
}

StepCheck check_step(const Scenario& sc) {
  StepCheck s;
  s.dt_s = sc.sim.dt_s;
  s.sampled = sc.sim.sampled;
  StabilityOptions opt;
  try {
    if (!sc.sim.sampled) {
      const ContinuousAnalysis c = analyse_continuous(sc, opt);
      s.analysed = true;
      s.rk4_max_step_s = c.rk4_max_step_s;
      s.max_real_part = c.max_real_part;
      char buf[200];
      if (!(c.max_real_part < 0.0)) {
        s.ok = false;
        std::snprintf(buf, sizeof buf,
                      "the linearised continuous loop is unstable (eigenvalue real part %.3g 1/s)",
                      c.max_real_part);
        s.note = buf;
      } else if (!(sc.sim.dt_s < c.rk4_max_step_s)) {
        s.ok = false;
        std::snprintf(buf, sizeof buf,
                      "RK4 step %.3g s is above the continuous loop's largest stable step %.3g s",
                      sc.sim.dt_s, c.rk4_max_step_s);
        s.note = buf;
      }
      return s;
    }
    s.rate_hz = sc.sim.rate_hz;
    const double period = 1.0 / sc.sim.rate_hz;
    const double substeps = std::ceil(period / sc.sim.dt_s - 1e-9);
    const int delay = std::max(0, sc.sim.delay_samples);
    const double cost = opt.poses * 2.0 * loop_state_size_bound(sc, delay) * substeps;
    if (cost > kPreflightMaxSampledSteps) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "sampled-loop analysis skipped (%.3g RK4 steps, above %.3g)",
                    cost, kPreflightMaxSampledSteps);
      s.note = buf;
      return s;
    }
    // "auto": the rule's gains, kept (StepCheck::auto_gain_scale) for the run to reuse.
    Scenario fixed = sc;
    if (sc.controller.gain_scale_auto) {
      s.auto_gain_scale = std::isfinite(sc.controller.gain_scale_auto_known)
                              ? sc.controller.gain_scale_auto_known
                              : auto_gain_scale(sc, sc.sim.rate_hz, sc.controller.gain_margin, opt);
      fixed.controller.gain_scale = s.auto_gain_scale;
      fixed.controller.gain_scale_auto = false;
    }
    const SampledAnalysis a = analyse_sampled(fixed, sc.sim.rate_hz, opt);
    s.analysed = true;
    s.spectral_radius = a.spectral_radius;
    if (!a.untrusted.empty()) {
      s.analysed = false;
      s.note = "no sampled-loop verdict: the linearisation cannot be trusted, " + a.untrusted;
    } else if (!(a.spectral_radius < 1.0)) {
      s.ok = false;
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "the sampled loop at %.4g Hz is unstable (spectral radius %.4f at t = %.2f s): "
                    "the rate is below the lowest stable rate",
                    sc.sim.rate_hz, a.spectral_radius, a.worst_t_s);
      s.note = buf;
    }
  } catch (const std::exception& e) {
    s.analysed = false;
    s.note = std::string("stability analysis failed: ") + e.what();
  }
  return s;
}

std::vector<std::string> Preflight::problems() const {
  std::vector<std::string> p;
  if (!start.feasible) {
    PathCheck s = start;
    std::string m = s.message();
    const std::string from = "leaves the feasible workspace";
    if (m.rfind(from, 0) == 0) m = "the start pose is infeasible at rest" + m.substr(from.size());
    p.push_back(m);
  }
  if (!path.feasible) p.push_back("the path " + path.message());
  if (!step.ok) p.push_back(step.note);
  if (!divergence_ok) p.push_back(divergence_note);
  return p;
}

std::vector<std::string> Preflight::hints() const {
  std::vector<std::string> h;
  if (!start.feasible)
    h.push_back("start the path at a pose `cdpr robot` or `cdpr workspace` shows feasible");
  if (!path.feasible)
    h.push_back(
        "shrink or move the path, lengthen its duration, or write one with `cdpr setup "
        "ROBOT.json`");
  if (!step.ok) {
    if (step.sampled)
      h.push_back("raise simulator.control.rate_hz or lower the gains (`cdpr stability`)");
    else if (step.rk4_max_step_s > 0.0) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "use simulator.dt_s <= %.1e s (`cdpr stability`)",
                    0.8 * step.rk4_max_step_s);
      h.push_back(buf);
    } else {
      h.push_back("lower the gains or check the controller (`cdpr stability`)");
    }
  }
  if (!divergence_ok)
    h.push_back("raise simulator.divergence above the initial offset, or lower the offset");
  return h;
}

std::string Preflight::tag() const {
  std::string t;
  auto add = [&t](const char* s) { t += (t.empty() ? "" : "+") + std::string(s); };
  if (!start.feasible) add("start");
  if (!path.feasible) add("workspace");
  if (!step.ok) add("step");
  if (!divergence_ok) add("divergence");
  return t.empty() ? "clean" : t;
}

bool PreflightCache::find_path(const std::string& key, PathCheck& out) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = path_.find(key);
  if (it == path_.end()) return false;
  out = it->second;
  return true;
}
void PreflightCache::put_path(const std::string& key, const PathCheck& v) {
  std::lock_guard<std::mutex> lock(mu_);
  path_.emplace(key, v);
}
bool PreflightCache::find_step(const std::string& key, StepCheck& out) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = step_.find(key);
  if (it == step_.end()) return false;
  out = it->second;
  return true;
}
void PreflightCache::put_step(const std::string& key, const StepCheck& v) {
  std::lock_guard<std::mutex> lock(mu_);
  step_.emplace(key, v);
}

Preflight preflight(const Scenario& sc, PreflightCache* cache, const std::string& path_key,
                    const std::string& step_key) {
  Preflight f;
  const RobotModel& robot = *sc.plant_robot;
  const double t_end =
      sc.sim.t_end_s > 0.0 ? sc.sim.t_end_s : recommended_end_time_s(*sc.trajectory);
  if (!(cache && !path_key.empty() && cache->find_path(path_key, f.path))) {
    f.path = check_path(robot, sc.plant.cables, *sc.trajectory, t_end);
    if (cache && !path_key.empty()) cache->put_path(path_key, f.path);
  }
  if (!(cache && !step_key.empty() && cache->find_step(step_key, f.step))) {
    f.step = check_step(sc);
    if (cache && !step_key.empty()) cache->put_step(step_key, f.step);
  }
  Reference ref;
  sc.trajectory->evaluate(0.0, ref);
  Pose start = ref.pose;
  start.p_world += sc.sim.offset_position_m;
  start.R_world_platform = exp_so3(sc.sim.offset_rotation_rad) * ref.pose.R_world_platform;
  f.start = check_rest_pose(robot, start);
  const double e_p = sc.sim.offset_position_m.norm(), e_r = sc.sim.offset_rotation_rad.norm();
  if (!(e_p < sc.sim.diverge_position_m) || !(e_r < sc.sim.diverge_rotation_rad)) {
    f.divergence_ok = false;
    char buf[240];
    std::snprintf(buf, sizeof buf,
                  "the divergence bounds (%.3g m, %.3g rad) are not above the initial offset "
                  "(%.3g m, %.3g rad): the run stops at its first step",
                  sc.sim.diverge_position_m, sc.sim.diverge_rotation_rad, e_p, e_r);
    f.divergence_note = buf;
  }
  return f;
}

}  // namespace cdpr
