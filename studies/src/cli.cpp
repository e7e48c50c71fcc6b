#include "cli.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

#include "cdpr/io/input_limits.hpp"
#include "cdpr/model/errors.hpp"

namespace cdpr::cli {
namespace {

std::map<std::string, Command>& registry() {
  static std::map<std::string, Command> r;
  return r;
}

// Usage lines by subcommand, for the formatter (CLI11 2.1 has no per-App usage string).
std::map<const CLI::App*, std::string>& usages() {
  static std::map<const CLI::App*, std::string> u;
  return u;
}

// As the help read before CLI11: usage, the one-line summary, the options, the details.
class Formatter : public CLI::Formatter {
 public:
  std::string make_help(const CLI::App* app, std::string name,
                        CLI::AppFormatMode mode) const override {
    if (mode == CLI::AppFormatMode::Sub || !usages().count(app))
      return CLI::Formatter::make_help(app, name, mode);
    std::ostringstream out;
    out << make_usage(app, name) << "\n" << app->get_description() << "\n";
    out << make_positionals(app) << make_groups(app, mode) << make_subcommands(app, mode);
    const std::string footer = make_footer(app);
    if (!footer.empty()) out << "\n" << footer;
    return out.str();
  }
  std::string make_usage(const CLI::App* app, std::string name) const override {
    auto it = usages().find(app);
    if (it == usages().end()) return CLI::Formatter::make_usage(app, name);
    return "usage: " + it->second + "\n";
  }
};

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

// "cdpr study merge": the chain of parsed subcommands.
std::string command_path(const CLI::App& root) {
  std::string path = root.get_name();
  for (const CLI::App* a = &root; !a->get_subcommands().empty();) {
    a = a->get_subcommands().front();
    path += " " + a->get_name();
  }
  return path;
}

int usage_error(const CLI::App& root, const std::string& what) {
  const std::string path = command_path(root);
  std::fprintf(stderr, "%s: error: %s (see %s --help)\n", path.c_str(), what.c_str(), path.c_str());
  return 2;
}

bool parse_double(const std::string& s, double& x) { return parse_finite_number(s, x); }

// A file name that is not UTF-8 cannot be written into the JSON outputs (which name their
// inputs), so it is refused before any work rather than after.
std::string non_utf8_argument(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (is_valid_utf8(arg)) continue;
    std::string shown;
    for (unsigned char c : arg) {
      char buf[8];
      if (c >= 0x20 && c < 0x7F) {
        shown += static_cast<char>(c);
      } else {
        std::snprintf(buf, sizeof buf, "\\x%02X", c);
        shown += buf;
      }
    }
    const std::string after =
        i > 1 && argv[i - 1][0] == '-' ? std::string(" (the value of ") + argv[i - 1] + ")" : "";
    return "argument " + std::to_string(i) + after + " \"" + shown +
           "\" is not valid UTF-8 (file names must be UTF-8)";
  }
  return "";
}

}  // namespace

CommandRegistrar::CommandRegistrar(Command c) { registry()[c.name] = std::move(c); }

void describe(CLI::App& app, const std::string& usage, const std::string& details) {
  usages()[&app] = usage;
  if (!details.empty()) app.footer(details);
}

CLI::Validator number(Bound bound) {
  return CLI::Validator(
      [bound](std::string& s) -> std::string {
        double x = 0;
        const bool ok = parse_double(s, x);
        if (ok && bound == Bound::None) return "";
        if (ok && bound == Bound::Positive && x > 0) return "";
        if (ok && bound == Bound::NonNegative && x >= 0) return "";
        const char* what = bound == Bound::Positive      ? "a number > 0"
                           : bound == Bound::NonNegative ? "a number >= 0"
                                                         : "a number";
        return std::string("expected ") + what + ", got \"" + s + "\"";
      },
      "");
}

CLI::Validator number_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        double x = 0;
        if (parse_double(s, x) && x >= lo && x <= hi) return "";
        return "expected a number in [" + format_shortest(lo) + ", " + format_shortest(hi) +
               "], got \"" + s + "\"";
      },
      "");
}

CLI::Validator integer(long at_least, long at_most) {
  return CLI::Validator(
      [at_least, at_most](std::string& s) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long v = std::strtol(s.c_str(), &end, 10);
        // strtol skips leading blanks and takes a sign; the whole text must be the integer.
        const bool plain = !s.empty() && (std::isdigit(static_cast<unsigned char>(s[0])) ||
                                          ((s[0] == '-' || s[0] == '+') && s.size() > 1 &&
                                           std::isdigit(static_cast<unsigned char>(s[1]))));
        if (!plain || *end != '\0' || errno == ERANGE || v < at_least || v > at_most)
          return "expected an integer " +
                 (at_most == kIntMax
                      ? ">= " + std::to_string(at_least)
                      : "in " + std::to_string(at_least) + ".." + std::to_string(at_most)) +
                 ", got \"" + s + "\"";
        return "";
      },
      "");
}

CLI::Validator one_of(std::vector<std::string> names) {
  std::string expected;
  for (std::size_t k = 0; k < names.size(); ++k)
    expected += (k == 0 ? "" : k + 1 == names.size() ? " or " : ", ") + names[k];
  return CLI::Validator(
      [names, expected](std::string& s) -> std::string {
        for (const auto& n : names)
          if (s == n) return "";
        return "expected " + expected + ", got \"" + s + "\"";
      },
      "");
}

void prepare_output(const std::string& option, const std::string& path, OutputKind kind) {
  namespace fs = std::filesystem;
  const bool folder_wanted = kind == OutputKind::Folder;
  auto fail = [&](const std::string& why) {
    throw UsageError(option + " \"" + path + "\": " + why);
  };
  if (path.empty()) fail(folder_wanted ? "expected a folder name" : "expected a file name");
  const fs::path target(path);
  std::error_code ec;
  const fs::file_status st = fs::status(target, ec);
  if (folder_wanted && fs::exists(st) && !fs::is_directory(st))
    fail("expected a folder, got an existing file");
  if (!folder_wanted && fs::is_directory(st)) fail("expected a file, got an existing folder");
  const fs::path folder =
      folder_wanted ? target : (target.has_parent_path() ? target.parent_path() : fs::path("."));
  ec.clear();
  fs::create_directories(folder, ec);
  if (ec) fail("cannot make the folder \"" + folder.string() + "\": " + ec.message());
  if (!fs::is_directory(folder, ec))
    fail("cannot make the folder \"" + folder.string() + "\": a file is in the way");
  // The outputs are written as temporary files in the folder, then renamed: the probe is one.
  const std::string probe = (folder / (".cdpr-write-probe." + std::to_string(::getpid()))).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    fail("cannot create a file in \"" + folder.string() + "\": " + std::strerror(err));
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

void refuse_input_as_output(const std::string& option, const std::string& path,
                            const std::string& input, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::equivalent(path, input, ec) && !ec)
    throw UsageError(option + " \"" + path + "\": expected a new file, got the input " + what +
                     " \"" + input + "\"");
}

int dispatch(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(top_help().c_str(), stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  const std::string bad_arg = non_utf8_argument(argc, argv);
  if (!bad_arg.empty()) {
    std::fprintf(stderr, "cdpr %s: error: %s\n", cmd.c_str(), bad_arg.c_str());
    return 2;
  }
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    std::fputs(top_help().c_str(), stdout);
    return 0;
  }
  auto it = registry().find(cmd);
  if (it == registry().end()) {
    std::fprintf(stderr, "cdpr: unknown command \"%s\"\n\n%s", cmd.c_str(), top_help().c_str());
    return 2;
  }
  CLI::App app("", "cdpr");
  // Set before the subcommand is added: a subcommand copies both from its parent.
  app.formatter(std::make_shared<Formatter>());
  app.option_defaults()->always_capture_default()->multi_option_policy(
      CLI::MultiOptionPolicy::TakeLast);  // a repeated option: the last one counts
  app.require_subcommand(1);
  CLI::App* sub = app.add_subcommand(it->first, it->second.summary);
  describe(*sub, it->second.usage, it->second.details);
  const Action action = it->second.configure(*sub);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);  // the help of the innermost parsed subcommand
    return 0;
  } catch (const CLI::ParseError& e) {
    return usage_error(app, e.what());
  }
  try {
    return action();
  } catch (const UsageError& e) {
    return usage_error(app, e.what());
  }
}

}  // namespace cdpr::cli
