#include "cli.hpp"

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace cdpr::cli {
namespace {

std::map<std::string, Command>& registry() {
  static std::map<std::string, Command> r;
  return r;
}

std::string top_help() {
  std::ostringstream os;
  os << "cdpr: benchmark and study harness for cable-driven parallel robots (KNTU CDRPM)\n\n"
        "usage: cdpr <command> [options]\n"
        "       cdpr <command> --help\n\ncommands:\n";
  for (const auto& [name, c] : registry()) {
    os << "  " << name;
    for (std::size_t k = name.size(); k < 12; ++k) os << ' ';
    os << c.summary << "\n";
  }
  return os.str();
}

}  // namespace

CommandRegistrar::CommandRegistrar(Command c) { registry()[c.name] = std::move(c); }

std::string Args::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it != values_.end()) return it->second;
  auto d = defaults_.find(name);
  return d == defaults_.end() ? std::string() : d->second;
}

double Args::get_double(const std::string& name) const {
  const std::string v = get(name);
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0')
    throw std::runtime_error("--" + name + ": expected a number, got \"" + v + "\"");
  return x;
}

long Args::get_long(const std::string& name) const {
  const std::string v = get(name);
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0')
    throw std::runtime_error("--" + name + ": expected an integer, got \"" + v + "\"");
  return x;
}

Args Command::parse(const std::vector<std::string>& argv) const {
  Args a;
  for (const auto& o : options)
    if (!o.value_name.empty()) a.defaults_[o.name] = o.default_value;
  for (std::size_t k = 0; k < argv.size(); ++k) {
    const std::string& s = argv[k];
    if (s.rfind("--", 0) != 0 || s == "--") {
      a.positional_.push_back(s);
      continue;
    }
    std::string key = s.substr(2), value;
    bool has_value = false;
    if (auto eq = key.find('='); eq != std::string::npos) {
      value = key.substr(eq + 1);
      key = key.substr(0, eq);
      has_value = true;
    }
    const Option* opt = nullptr;
    for (const auto& o : options)
      if (o.name == key) opt = &o;
    if (!opt)
      throw std::runtime_error("cdpr " + name + ": unknown option --" + key + " (see cdpr " + name +
                               " --help)");
    if (opt->value_name.empty()) {
      if (has_value) throw std::runtime_error("--" + key + " takes no value");
      a.flags_[key] = true;
    } else {
      if (!has_value) {
        if (k + 1 >= argv.size()) throw std::runtime_error("--" + key + " needs a value");
        value = argv[++k];
      }
      a.values_[key] = value;
    }
  }
  return a;
}

std::string Command::help_text() const {
  std::ostringstream os;
  os << "usage: " << usage << "\n\n" << summary << "\n";
  if (!details.empty()) os << "\n" << details << "\n";
  os << "\noptions:\n";
  for (const auto& o : options) {
    std::string lhs = "--" + o.name + (o.value_name.empty() ? "" : " " + o.value_name);
    os << "  " << lhs;
    for (std::size_t k = lhs.size(); k < 24; ++k) os << ' ';
    os << o.help;
    if (!o.default_value.empty()) os << " (default: " << o.default_value << ")";
    os << "\n";
  }
  os << "  --help                  show this help\n";
  return os.str();
}

int dispatch(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(top_help().c_str(), stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    std::fputs(top_help().c_str(), stdout);
    return 0;
  }
  auto it = registry().find(cmd);
  if (it == registry().end()) {
    std::fprintf(stderr, "cdpr: unknown command \"%s\"\n\n%s", cmd.c_str(), top_help().c_str());
    return 2;
  }
  std::vector<std::string> rest(argv + 2, argv + argc);
  for (const auto& s : rest)
    if (s == "--help" || s == "-h") {
      std::fputs(it->second.help_text().c_str(), stdout);
      return 0;
    }
  return it->second.run(it->second.parse(rest));
}

}  // namespace cdpr::cli
