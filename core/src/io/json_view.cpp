#include "cdpr/io/json_view.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "cdpr/io/input_limits.hpp"

namespace cdpr {

namespace {

// Refuses nesting deeper than kMaxJsonDepth with a non-recursive scan of the bytes (brackets
// outside strings and comments), before the parser or anything recursive sees the document.
void check_json_depth(const std::string& path, const std::string& text) {
  int depth = 0;
  long line = 1;
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n; ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
    } else if (c == '"') {
      for (++i; i < n && text[i] != '"'; ++i) {
        if (text[i] == '\\')
          ++i;
        else if (text[i] == '\n')
          ++line;  // invalid JSON; the parser reports it
      }
    } else if (c == '/' && i + 1 < n && text[i + 1] == '/') {
      while (i + 1 < n && text[i + 1] != '\n') ++i;
    } else if (c == '/' && i + 1 < n && text[i + 1] == '*') {
      for (i += 2; i + 1 < n && !(text[i] == '*' && text[i + 1] == '/'); ++i)
        if (text[i] == '\n') ++line;
      ++i;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        throw ConfigError(path + ": line " + std::to_string(line) +
                          ": arrays and objects nested deeper than " +
                          std::to_string(kMaxJsonDepth) + " levels (the limit for JSON inputs)");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

}  // namespace

nlohmann::json read_json_file(const std::string& path) {
  check_input_file(path, kMaxJsonFileBytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw ConfigError(path + ": cannot read file");
  check_json_depth(path, text);
  try {
    return nlohmann::json::parse(text, nullptr, true, /*ignore_comments=*/true);
  } catch (const nlohmann::json::exception& e) {  // parse errors and number overflow (1e999)
    // The library's text carries the line and column ("parse error at line 3, column 5").
    std::string what = e.what();
    const std::size_t tag = what.find("] ");
    if (what.rfind("[json.exception.", 0) == 0 && tag != std::string::npos)
      what = what.substr(tag + 2);
    throw ConfigError(path + ": invalid JSON: " + what);
  } catch (const std::exception& e) {
    throw ConfigError(path + ": cannot read file: " + e.what());
  }
}

std::string describe_json(const nlohmann::json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_object()) return "an object";
  if (j.is_array()) return std::to_string(j.size()) + " elements";
  return "a value";
}

JsonView::JsonView(const nlohmann::json& node, std::string file, std::string path)
    : node_(&node), file_(std::move(file)), path_(std::move(path)) {}

std::string JsonView::child_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void JsonView::fail(const std::string& message) const {
  throw ConfigError(file_ + ": " + (path_.empty() ? std::string("(top level)") : path_) + ": " +
                    message);
}

void JsonView::fail_field(const std::string& key, const std::string& message) const {
  throw ConfigError(file_ + ": " + child_path(key) + ": " + message);
}

void JsonView::require_object() const {
  if (!node_->is_object()) fail("expected an object, got " + describe_json(*node_));
}

void JsonView::require_array() const {
  if (!node_->is_array()) fail("expected an array, got " + describe_json(*node_));
}

bool JsonView::has(const std::string& key) const {
  return node_->is_object() && node_->contains(key);
}

JsonView JsonView::at(const std::string& key) const {
  require_object();
  auto it = node_->find(key);
  if (it == node_->end()) fail_field(key, "missing required field");
  return JsonView(*it, file_, child_path(key));
}

JsonView JsonView::at(std::size_t i) const {
  require_array();
  if (i >= node_->size()) fail("index " + std::to_string(i) + " out of range");
  return JsonView((*node_)[i], file_, path_ + "[" + std::to_string(i) + "]");
}

std::size_t JsonView::size() const {
  require_array();
  return node_->size();
}

double JsonView::as_number() const {
  if (!node_->is_number()) fail("expected a number, got " + describe_json(*node_));
  const double v = node_->get<double>();
  if (!std::isfinite(v)) fail("expected a finite number");
  return v;
}

Vec3 JsonView::as_vec3() const {
  if (!node_->is_array() || node_->size() != 3)
    fail("expected 3 numbers, got " +
         (node_->is_array() ? std::to_string(node_->size()) : describe_json(*node_)));
  Vec3 v;
  for (int k = 0; k < 3; ++k) v[k] = at(static_cast<std::size_t>(k)).as_number();
  return v;
}

double JsonView::number(const std::string& key) const { return at(key).as_number(); }

double JsonView::number_or(const std::string& key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

double JsonView::positive(const std::string& key) const {
  const double v = number(key);
  if (!(v > 0.0)) {
    std::ostringstream os;
    os.precision(6);
    os << v;
    fail_field(key, "expected a positive number, got " + os.str());
  }
  return v;
}

long JsonView::integer(const std::string& key) const {
  const JsonView v = at(key);
  if (!v.raw().is_number_integer()) v.fail("expected an integer, got " + describe_json(v.raw()));
  if (v.raw().is_number_unsigned() &&
      v.raw().get<std::uint64_t>() > static_cast<std::uint64_t>(LONG_MAX))
    v.fail("expected an integer <= " + std::to_string(LONG_MAX) + ", got " + v.raw().dump());
  return v.raw().get<long>();
}

long JsonView::integer_or(const std::string& key, long fallback) const {
  return has(key) ? integer(key) : fallback;
}

bool JsonView::boolean_or(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  const JsonView v = at(key);
  if (!v.raw().is_boolean()) v.fail("expected true or false, got " + describe_json(v.raw()));
  return v.raw().get<bool>();
}

std::string JsonView::string(const std::string& key) const {
  const JsonView v = at(key);
  if (!v.raw().is_string()) v.fail("expected a string, got " + describe_json(v.raw()));
  return v.raw().get<std::string>();
}

std::string JsonView::string_or(const std::string& key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

std::string JsonView::choice(const std::string& key,
                             std::initializer_list<const char*> choices) const {
  const std::string s = string(key);
  std::string list;
  for (const char* c : choices) {
    if (s == c) return s;
    list += (list.empty() ? "" : ", ") + std::string("\"") + c + "\"";
  }
  fail_field(key, "expected one of " + list + ", got \"" + s + "\"");
}

std::string JsonView::choice_or(const std::string& key, std::initializer_list<const char*> choices,
                                const std::string& fallback) const {
  return has(key) ? choice(key, choices) : fallback;
}

Vec3 JsonView::vec3(const std::string& key) const { return at(key).as_vec3(); }

Vec3 JsonView::vec3_or(const std::string& key, const Vec3& fallback) const {
  return has(key) ? vec3(key) : fallback;
}

std::vector<double> JsonView::numbers(const std::string& key, std::size_t expected_size) const {
  const JsonView v = at(key);
  if (!v.raw().is_array() || v.raw().size() != expected_size)
    v.fail("expected " + std::to_string(expected_size) + " numbers, got " +
           (v.raw().is_array() ? std::to_string(v.raw().size()) : describe_json(v.raw())));
  std::vector<double> out(expected_size);
  for (std::size_t i = 0; i < expected_size; ++i) out[i] = v.at(i).as_number();
  return out;
}

void JsonView::only_keys(std::initializer_list<const char*> allowed) const {
  only_keys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void JsonView::only_keys(const std::vector<std::string>& allowed) const {
  require_object();
  for (auto it = node_->begin(); it != node_->end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) != allowed.end()) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    fail_field(it.key(), "unknown field (expected one of: " + list + ")");
  }
}

}  // namespace cdpr
