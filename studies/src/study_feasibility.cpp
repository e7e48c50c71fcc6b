#include "study_feasibility.hpp"

#include <cstdio>

#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/errors.hpp"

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

}  // namespace cdpr::study
