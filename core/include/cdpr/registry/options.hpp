// Typed options of a registry entry: the schema (what an entry accepts, with defaults and a
// description) and the values handed to its factory. No JSON: the io layer reads values from
// JSON against a schema (cdpr/io/options_json.hpp), and programs may fill them directly.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "cdpr/model/errors.hpp"
#include "cdpr/model/types.hpp"

namespace cdpr {

enum class OptionKind {
  Number,   ///< a finite double
  Integer,  ///< a whole number (seeds, counts)
  Boolean,
  Text,        ///< a string
  Path,        ///< a file name; the io layer resolves it against the referring file's folder
  Vector3,     ///< 3 numbers
  Quaternion,  ///< 4 numbers [w, x, y, z], a unit quaternion within 1e-6
  Vector6,     ///< 6 numbers, or one number for all six
};
const char* to_string(OptionKind kind);

/// One typed value. Only the member of its kind is meaningful.
struct OptionValue {
  OptionKind kind = OptionKind::Number;
  double number = 0.0;
  long integer = 0;
  bool boolean = false;
  std::string text;                                                          ///< Text and Path
  Eigen::Matrix<double, 6, 1> vector = Eigen::Matrix<double, 6, 1>::Zero();  ///< Vec3/Quat/Vec6

  static OptionValue of_number(double v);
  static OptionValue of_integer(long v);
  static OptionValue of_boolean(bool v);
  static OptionValue of_text(std::string v, OptionKind kind = OptionKind::Text);
  static OptionValue of_vec3(const Vec3& v);
  static OptionValue of_quat(double w, double x, double y, double z);
  static OptionValue of_vec6(const Vec6& v);
  /// For help texts: "0.2", "[1, 1, 1]", "\"exact\"", "true".
  std::string describe() const;
};

struct OptionSpec {
  std::string name;           ///< the JSON field, with its unit suffix ("radius_m")
  OptionValue default_value;  ///< its kind is the option's kind
  std::string description;    ///< one line
  bool required = false;      ///< no default: the user must give it
};

using OptionSchema = std::vector<OptionSpec>;

/// The values of one entry's options, every option of the schema present (defaults filled in).
class OptionValues {
 public:
  OptionValues() = default;
  /// All defaults of `schema` (required options left out).
  explicit OptionValues(const OptionSchema& schema);

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  void set(const std::string& name, OptionValue v) { values_[name] = std::move(v); }
  /// Typed getters; throw OptionError if the option is missing or of another kind.
  double number(const std::string& name) const;
  long integer(const std::string& name) const;
  bool boolean(const std::string& name) const;
  const std::string& text(const std::string& name) const;  ///< Text or Path
  Vec3 vec3(const std::string& name) const;
  Quat quat(const std::string& name) const;  ///< normalised
  Vec6 vec6(const std::string& name) const;
  const std::map<std::string, OptionValue>& all() const { return values_; }

 private:
  const OptionValue& get(const std::string& name, OptionKind kind) const;
  std::map<std::string, OptionValue> values_;
};

}  // namespace cdpr
