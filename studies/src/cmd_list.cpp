// `cdpr list [FAMILY]`: every registered controller, tension-distribution method, cable model,
// disturbance and trajectory, with its description and options. Printed from the registries,
// so an entry added in one file (or by a program that links the library) shows up here.
#include <cstdio>
#include <memory>
#include <string>

#include "cdpr/control/controller.hpp"
#include "cdpr/dynamics/disturbance.hpp"
#include "cdpr/dynamics/dynamics.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "cdpr/trajectory/trajectory.hpp"
#include "cli.hpp"

namespace cdpr::cli {
namespace {

struct ListArgs {
  std::string family;  ///< empty: all
};

int run_list(const ListArgs& a) {
  auto show = [&](const char* name, const char* field, const std::string& help) {
    if (!a.family.empty() && a.family != name) return;
    std::printf("%s (scenario field %s):\n%s\n", name, field, help.c_str());
  };
  show("controllers", "controller.type", registry_help(controller_registry()));
  show("tension_methods", "controller.tension_distribution",
       registry_help(tension_method_registry()));
  show("cable_models", "plant.cable_model", registry_help(cable_model_registry()));
  show("disturbances", "plant.disturbance.type", registry_help(disturbance_registry()));
  show("trajectories", "trajectory.type", registry_help(trajectory_registry()));
  return 0;
}

Action configure(CLI::App& app) {
  auto a = std::make_shared<ListArgs>();
  app.add_option("FAMILY", a->family, "only this family")
      ->check(one_of(
          {"controllers", "tension_methods", "cable_models", "disturbances", "trajectories"}));
  return [a] { return run_list(*a); };
}

const CommandRegistrar reg({"list", "list the registered controllers, methods, models, paths",
                            "cdpr list [controllers|tension_methods|cable_models|disturbances|"
                            "trajectories]",
                            "Each entry with its one-line description and its options (kind, "
                            "default, meaning).",
                            configure});

}  // namespace
}  // namespace cdpr::cli
