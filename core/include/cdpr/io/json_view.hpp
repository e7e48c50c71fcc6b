// Validating access to JSON configuration files.
//
// Every error names the file, the field path and what was expected, e.g.
//   "robot.json: cables[3].frame_anchor_m: expected 3 numbers, got 2".
#pragma once

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "cdpr/model/errors.hpp"
#include "cdpr/model/types.hpp"

namespace cdpr {

/// Reads a JSON file; throws ConfigError naming the file on I/O or parse failure.
nlohmann::json read_json_file(const std::string& path);

/// A node of a JSON document together with where it came from.
class JsonView {
 public:
  JsonView(const nlohmann::json& node, std::string file, std::string path = "");

  const nlohmann::json& raw() const { return *node_; }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

  bool has(const std::string& key) const;
  JsonView at(const std::string& key) const;  ///< throws if missing
  JsonView at(std::size_t i) const;
  std::size_t size() const;  ///< array length (throws if not an array)

  double number(const std::string& key) const;  ///< finite number, throws if missing
  double number_or(const std::string& key, double fallback) const;
  double positive(const std::string& key) const;  ///< finite and > 0
  long integer(const std::string& key) const;
  long integer_or(const std::string& key, long fallback) const;
  bool boolean_or(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string string_or(const std::string& key, const std::string& fallback) const;
  /// A string that must be one of `choices`.
  std::string choice(const std::string& key, std::initializer_list<const char*> choices) const;
  std::string choice_or(const std::string& key, std::initializer_list<const char*> choices,
                        const std::string& fallback) const;
  Vec3 vec3(const std::string& key) const;
  Vec3 vec3_or(const std::string& key, const Vec3& fallback) const;
  std::vector<double> numbers(const std::string& key, std::size_t expected_size) const;

  // The node itself, as a value.
  double as_number() const;
  Vec3 as_vec3() const;

  void require_object() const;
  void require_array() const;
  /// Throws on any key not in `allowed` (catches misspelt fields).
  void only_keys(std::initializer_list<const char*> allowed) const;
  void only_keys(const std::vector<std::string>& allowed) const;

  /// Throws ConfigError "file: path.field: message".
  [[noreturn]] void fail(const std::string& message) const;
  [[noreturn]] void fail_field(const std::string& key, const std::string& message) const;

  std::string child_path(const std::string& key) const;

 private:
  const nlohmann::json* node_;
  std::string file_;
  std::string path_;
};

/// A short description of a JSON value's type, for error messages ("a string", "3 numbers").
std::string describe_json(const nlohmann::json& j);

}  // namespace cdpr
