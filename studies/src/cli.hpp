// A minimal subcommand framework: each subcommand registers itself from its own file with a
// static CommandRegistrar, declares its options, and gets --help for free.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace cdpr::cli {

struct Option {
  std::string name;        ///< without the leading "--"
  std::string value_name;  ///< empty for a flag
  std::string help;
  std::string default_value;
};

/// Parsed arguments of one subcommand.
class Args {
 public:
  bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string get(const std::string& name) const;  ///< value or the option's default
  double get_double(const std::string& name) const;
  long get_long(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  friend struct Command;
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> flags_;
  std::map<std::string, std::string> defaults_;
  std::vector<std::string> positional_;
};

struct Command {
  std::string name;
  std::string summary;  ///< one line
  std::string usage;    ///< e.g. "cdpr simulate CONFIG.json [options]"
  std::string details;  ///< paragraphs after the usage line
  std::vector<Option> options;
  std::function<int(const Args&)> run;

  /// Parses argv for this command; throws std::runtime_error on an unknown option.
  Args parse(const std::vector<std::string>& argv) const;
  std::string help_text() const;
};

struct CommandRegistrar {
  explicit CommandRegistrar(Command c);
};

int dispatch(int argc, char** argv);

}  // namespace cdpr::cli
