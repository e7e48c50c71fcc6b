#include "study_feasibility.hpp"

#include <cstdio>
#include <cstdlib>
#include <random>

#include "cdpr/io/scenario_json.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/so3.hpp"

namespace cdpr::study {

HomeHold hold_at_home(const RobotModel& robot) {
  KinematicsData kd(robot);
  inverse_kinematics(robot, Pose{}, kd);
  const Mat6M W = -kd.J.transpose();
  HomeHold h;
  h.td = tension_method("exact").solve(W, robot.gravity_wrench(Mat3::Identity()),
                                       robot.tension_bounds(), h.tensions_N);
  h.feasible = td_success(h.td.status);
  return h;
}

void require_feasible_home(const Scenario& sc, const nlohmann::json& scenario,
                           const std::string& base_dir, const std::string& where) {
  Reference ref;
  sc.trajectory->evaluate(0.0, ref);
  const bool at_home = ref.pose.p_world.norm() <= 1e-12 &&
                       (ref.pose.R_world_platform - Mat3::Identity()).norm() <= 1e-12;
  if (!at_home) return;
  const HomeHold h = hold_at_home(*sc.plant_robot);
  if (h.feasible) return;
  std::string robot = "(inline robot)";
  if (scenario.contains("robot") && scenario["robot"].is_string()) {
    robot = scenario["robot"].get<std::string>();
    if (!base_dir.empty() && !robot.empty() && robot[0] != '/') robot = base_dir + "/" + robot;
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "exact distribution: %s, bound violation %.4g N",
                to_string(h.td.status), h.td.bound_violation_N);
  throw ConfigError(where + ": robot " + robot +
                    ": the home pose (p = 0, R = I), where this run starts, is infeasible under "
                    "gravity (" +
                    buf + "); `cdpr robot` prints the robot's summary");
}

std::vector<nlohmann::json> workspace_sample_values(const JsonView& v, const std::string& base_dir,
                                                    const nlohmann::json& base_scenario) {
  v.require_object();
  v.only_keys({"count", "seed", "wrench_box", "orientation_rad", "margin_N", "extent"});
  const long count = v.integer("count");
  if (count < 1 || count > 100000) v.fail_field("count", "expected 1 to 100000 samples");
  const std::uint64_t seed = static_cast<std::uint64_t>(v.integer_or("seed", 1));
  Vec6 box = Vec6::Zero();
  if (v.has("wrench_box")) {
    const auto b = v.numbers("wrench_box", 6);
    for (int k = 0; k < 6; ++k) box[k] = std::abs(b[static_cast<std::size_t>(k)]);
  }
  const Vec3 rot = v.vec3_or("orientation_rad", Vec3::Zero());
  const double margin = v.number_or("margin_N", 0.0);
  const double extent = v.number_or("extent", 0.8);  // fraction of the frame half sizes
  if (!(extent > 0 && extent <= 1)) v.fail_field("extent", "expected a fraction in (0, 1]");
  // The robot of the base scenario (validated again when the runs are built).
  const Scenario sc = scenario_from_json(base_scenario, v.file(), base_dir);
  const RobotModel& robot = *sc.plant_robot;
  KinematicsData kin(robot);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<nlohmann::json> out;
  const Mat3 R = exp_so3(rot);
  const Vec6 G = robot.gravity_wrench(R);
  const TensionBounds bounds = robot.tension_bounds().shrunk(margin);
  VecM t(robot.num_cables());
  const TdSolveFn exact = tension_method("exact").solve;
  // Rejection sampling: a pose is feasible when gravity plus every vertex of the disturbance
  // box can be produced within [t_min + margin, t_max - margin] (by convexity of the feasible
  // wrench set, the vertices suffice).
  long attempts = 0;
  while (static_cast<long>(out.size()) < count) {
    if (++attempts > 1000 * count)
      v.fail("found too few feasible poses: loosen wrench_box or margin_N");
    Pose x;
    x.R_world_platform = R;
    for (int k = 0; k < 3; ++k)
      x.p_world[k] = extent * robot.params().frame_half_extent_m[k] * u(rng);
    inverse_kinematics(robot, x, kin);
    const Mat6M W = -kin.J.transpose();
    bool ok = true;
    for (int vtx = 0; vtx < 64 && ok; ++vtx) {
      Vec6 F = G;
      for (int k = 0; k < 6; ++k) F[k] += ((vtx >> k) & 1 ? 1.0 : -1.0) * box[k];
      ok = td_success(exact(W, F, bounds, t).status);
      if (box.isZero()) break;
    }
    if (ok) {
      char buf[3][24];
      nlohmann::json p = nlohmann::json::array();
      for (int k = 0; k < 3; ++k) {
        // Rounded to 0.1 mm so the value reads well in tables; still feasible by the margin.
        std::snprintf(buf[k], sizeof buf[k], "%.4f", x.p_world[k]);
        p.push_back(std::strtod(buf[k], nullptr));
      }
      out.push_back(p);
    }
  }
  return out;
}

}  // namespace cdpr::study
