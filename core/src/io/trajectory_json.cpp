#include "cdpr/io/trajectory_json.hpp"

#include "cdpr/io/options_json.hpp"

namespace cdpr {

std::unique_ptr<Trajectory> trajectory_from_json(const JsonView& v, const std::string& base_dir) {
  v.require_object();
  const TrajectoryRegistry& reg = trajectory_registry();
  const std::string type = v.string("type");
  if (!reg.find(type))
    v.fail_field("type", "expected one of " + reg.choices() + ", got \"" + type + "\"");
  const TrajectoryEntry& e = reg.at(type);
  const OptionValues o = read_options(v, e.options, {"type"}, base_dir);
  return with_option_errors(v, [&] { return e.make(o); });
}

}  // namespace cdpr
