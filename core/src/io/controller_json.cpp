#include "cdpr/io/controller_json.hpp"

#include "cdpr/io/options_json.hpp"

namespace cdpr {
namespace {

Vec6 read_gain6(const JsonView& v, const std::string& key, const Vec6& fallback) {
  if (!v.has(key)) return fallback;
  const JsonView g = v.at(key);
  if (g.raw().is_number()) return Vec6::Constant(g.as_number());
  const auto n = v.numbers(key, 6);
  Vec6 out;
  for (int k = 0; k < 6; ++k) out[k] = n[static_cast<std::size_t>(k)];
  return out;
}

}  // namespace

ControllerConfig controller_config_from_json(const JsonView& v,
                                             const std::vector<std::string>& extra_keys) {
  v.require_object();
  const ControllerRegistry& reg = controller_registry();
  ControllerConfig c;
  if (v.has("type")) {
    c.type = v.string("type");
    if (!reg.find(c.type))
      v.fail_field("type", "expected one of " + reg.choices() + ", got \"" + c.type + "\"");
  }
  const ControllerEntry& entry = reg.at(c.type);
  std::vector<std::string> common = {"type"};
  for (const OptionSpec& s : reg.common_options()) common.push_back(s.name);
  common.insert(common.end(), extra_keys.begin(), extra_keys.end());
  // Checks every key (common, extra and the type's own) and reads the type's own options.
  c.options = read_options(v, entry.options, common);

  c.Kpw = read_gain6(v, "Kpw", c.Kpw);
  c.Kvw = read_gain6(v, "Kvw", c.Kvw);
  c.Kpj = v.number_or("Kpj", c.Kpj);
  c.Kvj = v.number_or("Kvj", c.Kvj);
  if (v.has("tension_distribution")) {
    c.tension_distribution = v.string("tension_distribution");
    const TensionMethodRegistry& td = tension_method_registry();
    if (!td.find(c.tension_distribution))
      v.fail_field("tension_distribution",
                   "expected one of " + td.choices() + ", got \"" + c.tension_distribution + "\"");
  }
  c.tension_rate_limit_N = v.number_or("tension_rate_limit_N", c.tension_rate_limit_N);
  if (!(c.tension_rate_limit_N > 0.0))
    v.fail_field("tension_rate_limit_N",
                 "expected a positive number of N, got " + format_shortest(c.tension_rate_limit_N));
  c.stretch_compensation_EA_N =
      v.number_or("stretch_compensation_EA_N", c.stretch_compensation_EA_N);
  if (!(c.stretch_compensation_EA_N >= 0.0))
    v.fail_field("stretch_compensation_EA_N",
                 "expected 0 (none) or an axial stiffness > 0 N, got " +
                     format_shortest(c.stretch_compensation_EA_N));
  c.guard = v.choice_or("tension_guard", {"none", "null_space_shift"}, "none") == "none"
                ? TensionGuard::None
                : TensionGuard::NullSpaceShift;
  c.coriolis_feedforward = v.boolean_or("coriolis_feedforward", false);
  c.joint_loop = v.boolean_or("joint_loop", false);
  if (v.has("gain_scale")) {
    const JsonView g = v.at("gain_scale");
    if (g.raw().is_string()) {
      if (g.raw().get<std::string>() != "auto")
        v.fail_field("gain_scale", "expected a positive number or \"auto\", got \"" +
                                       g.raw().get<std::string>() + "\"");
      c.gain_scale_auto = true;
    } else {
      c.gain_scale = v.number("gain_scale");
      if (!(c.gain_scale > 0.0))
        v.fail_field("gain_scale", "expected a positive number or \"auto\", got " +
                                       format_shortest(c.gain_scale));
    }
  }
  c.gain_margin = v.number_or("gain_margin", c.gain_margin);
  std::string why;
  if (!c.validate(&why)) v.fail(why);
  return c;
}

}  // namespace cdpr
