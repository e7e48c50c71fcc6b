#include "cdpr/registry/options.hpp"

#include <cmath>
#include <sstream>

#include "cdpr/registry/registry.hpp"

namespace cdpr {

const char* to_string(OptionKind kind) {
  switch (kind) {
    case OptionKind::Number:
      return "number";
    case OptionKind::Integer:
      return "integer";
    case OptionKind::Boolean:
      return "true or false";
    case OptionKind::Text:
      return "string";
    case OptionKind::Path:
      return "file name";
    case OptionKind::Vector3:
      return "3 numbers";
    case OptionKind::Quaternion:
      return "unit quaternion [w, x, y, z]";
    case OptionKind::Vector6:
      return "6 numbers or one";
  }
  return "?";
}

OptionValue OptionValue::of_number(double v) {
  OptionValue o;
  o.kind = OptionKind::Number;
  o.number = v;
  return o;
}
OptionValue OptionValue::of_integer(long v) {
  OptionValue o;
  o.kind = OptionKind::Integer;
  o.integer = v;
  return o;
}
OptionValue OptionValue::of_boolean(bool v) {
  OptionValue o;
  o.kind = OptionKind::Boolean;
  o.boolean = v;
  return o;
}
OptionValue OptionValue::of_text(std::string v, OptionKind kind) {
  OptionValue o;
  o.kind = kind;
  o.text = std::move(v);
  return o;
}
OptionValue OptionValue::of_vec3(const Vec3& v) {
  OptionValue o;
  o.kind = OptionKind::Vector3;
  o.vector.head<3>() = v;
  return o;
}
OptionValue OptionValue::of_quat(double w, double x, double y, double z) {
  OptionValue o;
  o.kind = OptionKind::Quaternion;
  o.vector.head<4>() << w, x, y, z;
  return o;
}
OptionValue OptionValue::of_vec6(const Vec6& v) {
  OptionValue o;
  o.kind = OptionKind::Vector6;
  o.vector = v;
  return o;
}

std::string OptionValue::describe() const {
  std::ostringstream os;
  os.precision(6);
  auto list = [&](int n) {
    os << '[';
    for (int k = 0; k < n; ++k) os << (k ? ", " : "") << vector[k];
    os << ']';
  };
  switch (kind) {
    case OptionKind::Number:
      os << number;
      break;
    case OptionKind::Integer:
      os << integer;
      break;
    case OptionKind::Boolean:
      os << (boolean ? "true" : "false");
      break;
    case OptionKind::Text:
    case OptionKind::Path:
      os << '"' << text << '"';
      break;
    case OptionKind::Vector3:
      list(3);
      break;
    case OptionKind::Quaternion:
      list(4);
      break;
    case OptionKind::Vector6:
      if ((vector.array() == vector[0]).all())
        os << vector[0];
      else
        list(6);
      break;
  }
  return os.str();
}

OptionValues::OptionValues(const OptionSchema& schema) {
  for (const OptionSpec& s : schema)
    if (!s.required) values_[s.name] = s.default_value;
}

const OptionValue& OptionValues::get(const std::string& name, OptionKind kind) const {
  const auto it = values_.find(name);
  if (it == values_.end()) throw OptionError(name, "missing (no value and no default)");
  const bool text_like =
      (kind == OptionKind::Text || kind == OptionKind::Path) &&
      (it->second.kind == OptionKind::Text || it->second.kind == OptionKind::Path);
  if (it->second.kind != kind && !text_like)
    throw OptionError(name, std::string("expected a ") + to_string(kind) + ", got a " +
                                to_string(it->second.kind));
  return it->second;
}

double OptionValues::number(const std::string& name) const {
  return get(name, OptionKind::Number).number;
}
long OptionValues::integer(const std::string& name) const {
  return get(name, OptionKind::Integer).integer;
}
bool OptionValues::boolean(const std::string& name) const {
  return get(name, OptionKind::Boolean).boolean;
}
const std::string& OptionValues::text(const std::string& name) const {
  return get(name, OptionKind::Text).text;
}
Vec3 OptionValues::vec3(const std::string& name) const {
  return get(name, OptionKind::Vector3).vector.head<3>();
}
Quat OptionValues::quat(const std::string& name) const {
  const auto& v = get(name, OptionKind::Quaternion).vector;
  return Quat(v[0], v[1], v[2], v[3]).normalized();
}
Vec6 OptionValues::vec6(const std::string& name) const {
  return get(name, OptionKind::Vector6).vector;
}

std::string describe_options(const OptionSchema& schema, const std::string& indent) {
  std::string s;
  for (const OptionSpec& o : schema) {
    s += indent + o.name + " (" + to_string(o.default_value.kind) + ", " +
         (o.required ? std::string("required") : "default " + o.default_value.describe()) +
         "): " + o.description + "\n";
  }
  return s;
}

}  // namespace cdpr
