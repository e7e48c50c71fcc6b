// The library's one exception type for bad input. No JSON here: real-time headers include it.
#pragma once

#include <charconv>
#include <stdexcept>
#include <string>

namespace cdpr {

/// A bad input file, field or option. The message is complete and meant for the user
/// ("robot.json: cable 4 (cables[3].frame_anchor_m): expected 3 numbers, got 2").
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A bad value of one named option, thrown by a registry entry's factory. The io layer that
/// read the option turns it into a ConfigError naming the file and the field path.
class OptionError : public ConfigError {
 public:
  OptionError(std::string option, const std::string& message)
      : ConfigError(option + ": " + message), option_(std::move(option)), message_(message) {}
  const std::string& option() const { return option_; }
  const std::string& message() const { return message_; }

 private:
  std::string option_;
  std::string message_;
};

/// A cable's name for a person: "cable 4 (cables[3])", its 1-based number (the numbering of
/// log columns and fits) and its JSON path (0-based, as in the file).
std::string cable_name(int index0);

/// `text` with every JSON path of a cable, "cables[3]" or "cables[3].pulley.axis", spelled
/// "cable 4 (cables[3])", "cable 4 (cables[3].pulley.axis)". Paths already in parentheses are
/// left as they are, so applying it twice changes nothing.
std::string name_cables(const std::string& text);

/// The shortest text that reads back as `v`, for error messages ("0.2", "-1e-300").
inline std::string format_shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace cdpr
