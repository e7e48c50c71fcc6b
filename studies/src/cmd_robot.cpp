// `cdpr robot`: validate a robot file and print its summary.
#include <cstdio>
#include <iostream>

#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cli.hpp"

namespace cdpr::cli {
namespace {

int run_robot(const Args& args) {
  if (args.positional().size() != 1)
    throw std::runtime_error("cdpr robot: expected one robot JSON file (see cdpr robot --help)");
  const RobotModel robot = load_robot(args.positional()[0]);
  if (args.flag("json")) {
    std::cout << robot_to_json(robot).dump(2) << "\n";
    return 0;
  }
  KinematicsData kd(robot);
  inverse_kinematics(robot, Pose{}, kd);
  std::printf("%s: valid\n  name: %s\n  cables: %d\n  mass: %g kg\n  tension range: [%g, %g] N\n",
              args.positional()[0].c_str(), robot.name().c_str(), robot.num_cables(),
              robot.mass_kg(), robot.t_min_N(), robot.t_max_N());
  std::printf("  cable lengths at home (m):");
  for (int i = 0; i < robot.num_cables(); ++i) std::printf(" %.4f", kd.L[i]);
  std::printf("\n");
  return 0;
}

const CommandRegistrar reg({"robot",
                            "validate a robot JSON file and print a summary",
                            "cdpr robot ROBOT.json [--json]",
                            "Loads the robot with full validation; errors name the field.",
                            {{"json", "", "print the normalised robot as JSON", ""}},
                            run_robot});

}  // namespace
}  // namespace cdpr::cli
