// `cdpr robot`: validate a robot file and print its summary.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "cdpr/io/robot_json.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cli.hpp"

namespace cdpr::cli {
namespace {

struct RobotArgs {
  std::string robot;
  bool json = false;
};

int run_robot(const RobotArgs& a) {
  const RobotModel robot = load_robot(a.robot);
  if (a.json) {
    std::cout << robot_to_json(robot).dump(2) << "\n";
    return 0;
  }
  KinematicsData kd(robot);
  inverse_kinematics(robot, Pose{}, kd);
  std::printf("%s: valid\n  name: %s\n  cables: %d\n  mass: %g kg\n  tension range: [%g, %g] N\n",
              a.robot.c_str(), robot.name().c_str(), robot.num_cables(), robot.mass_kg(),
              robot.t_min_N(), robot.t_max_N());
  std::printf("  cable lengths at home (m):");
  for (int i = 0; i < robot.num_cables(); ++i) std::printf(" %.4f", kd.L[i]);
  std::printf("\n");
  return 0;
}

Action configure(CLI::App& app) {
  auto a = std::make_shared<RobotArgs>();
  app.add_option("ROBOT.json", a->robot, "robot file")->required()->check(CLI::ExistingFile);
  app.add_flag("--json", a->json, "print the normalised robot as JSON");
  return [a] { return run_robot(*a); };
}

const CommandRegistrar reg({"robot", "validate a robot JSON file and print a summary",
                            "cdpr robot ROBOT.json [--json]",
                            "Loads the robot with full validation; errors name the field.",
                            configure});

}  // namespace
}  // namespace cdpr::cli
