#include "cdpr/io/options_json.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>

namespace cdpr {

namespace {

constexpr double kUnitQuatTol = 1e-6;  // the same tolerance as the trajectory CSV reader

std::string fmt(double v) {  // shortest text that reads back as v
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

OptionValue read_option(const JsonView& v, const std::string& key, OptionKind kind,
                        const std::string& base_dir) {
  switch (kind) {
    case OptionKind::Number:
      return OptionValue::of_number(v.number(key));
    case OptionKind::Integer:
      return OptionValue::of_integer(v.integer(key));
    case OptionKind::Boolean:
      return OptionValue::of_boolean(v.boolean_or(key, false));
    case OptionKind::Text:
      return OptionValue::of_text(v.string(key));
    case OptionKind::Path: {
      const std::filesystem::path p(v.string(key));
      return OptionValue::of_text(p.is_absolute() || base_dir.empty()
                                      ? p.string()
                                      : (std::filesystem::path(base_dir) / p).string(),
                                  OptionKind::Path);
    }
    case OptionKind::Vector3:
      return OptionValue::of_vec3(v.vec3(key));
    case OptionKind::Quaternion: {
      const std::vector<double> q = v.numbers(key, 4);
      const double norm = Quat(q[0], q[1], q[2], q[3]).norm();
      if (!(std::abs(norm - 1.0) <= kUnitQuatTol))
        v.fail_field(key,
                     "expected a unit quaternion [w, x, y, z] (norm within 1e-6 of 1), got norm " +
                         fmt(norm));
      return OptionValue::of_quat(q[0], q[1], q[2], q[3]);
    }
    case OptionKind::Vector6: {
      if (v.at(key).raw().is_number()) return OptionValue::of_vec6(Vec6::Constant(v.number(key)));
      const std::vector<double> n = v.numbers(key, 6);
      return OptionValue::of_vec6(Eigen::Map<const Vec6>(n.data()));
    }
  }
  v.fail_field(key, "unsupported option kind");
}

OptionValues read_options(const JsonView& v, const OptionSchema& schema,
                          const std::vector<std::string>& also_allowed,
                          const std::string& base_dir) {
  v.require_object();
  std::vector<std::string> keys = also_allowed;
  for (const OptionSpec& s : schema) keys.push_back(s.name);
  v.only_keys(keys);
  OptionValues out(schema);
  for (const OptionSpec& s : schema) {
    if (v.has(s.name))
      out.set(s.name, read_option(v, s.name, s.default_value.kind, base_dir));
    else if (s.required)
      v.fail_field(s.name, "missing required field");
  }
  return out;
}

}  // namespace cdpr
