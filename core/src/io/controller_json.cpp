#include "cdpr/io/controller_json.hpp"

#include "cdpr/io/options_json.hpp"

namespace cdpr {

ControllerConfig controller_config_from_json(const JsonView& v,
                                             const std::vector<std::string>& extra_keys) {
  v.require_object();
  ControllerConfig c;
  std::vector<std::string> allowed = extra_keys;
  // The common options ("type" first, so that the type's own options are known below).
  for (const ControllerOption& o : controller_options()) {
    allowed.push_back(o.name);
    if (!v.has(o.name)) continue;
    const OptionValue x = (o.flags & ControllerOption::kOrAuto) && v.at(o.name).raw().is_string()
                              ? OptionValue::of_text(v.string(o.name))
                              : read_option(v, o.name, o.default_value().kind);
    if (o.check) {
      const std::string bad = o.check(x);
      if (!bad.empty()) v.fail_field(o.name, bad);
    }
    o.set(c, x);
  }
  // A scale read from a file is bounded (docs/INPUT_LIMITS.md): 1e300 overflows every gain.
  // The "auto" rule and the stability scans compute scales outside it, so validate() does not.
  if (v.has("gain_scale") && !c.gain_scale_auto &&
      !(c.gain_scale >= kMinGainScale && c.gain_scale <= kMaxGainScale))
    v.fail_field("gain_scale",
                 "expected \"auto\" or a scale in [" + format_shortest(kMinGainScale) + ", " +
                     format_shortest(kMaxGainScale) + "], got " + format_shortest(c.gain_scale));
  // Checks every key (common, extra and the type's own) and reads the type's own options.
  c.options = read_options(v, controller_registry().at(c.type).options, allowed);
  std::string why;
  if (!c.validate(&why)) v.fail(why);
  return c;
}

}  // namespace cdpr
