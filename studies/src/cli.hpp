// The `cdpr` subcommand registry on CLI11: each studies/src/cmd_*.cpp registers its subcommand
// from its own file with a static CommandRegistrar whose `configure` declares the options on
// a CLI::App and returns the action to run after a successful parse. Typed options, `--`,
// --help and the error messages come from CLI11; the validators below word the errors as
// "--name: expected ..., got "value"".
//
// Exit statuses: 0 ok; 2 a command-line error (bad option value, unknown option, missing
// argument: a one-line message naming it); 1 bad input found later (a file's content, a
// spec); commands may add their own (simulate: 3 diverged, study: 130 interrupted, robot import:
// 4 a model the robot format cannot represent).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cdpr::cli {

/// A command-line error found in an action (e.g. a positional CLI11 cannot require because
/// another form of the command has none): reported like a parse error, exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using Action = std::function<int()>;

struct Command {
  std::string name;
  std::string summary;  ///< one line, for the `cdpr --help` listing
  std::string usage;    ///< e.g. "cdpr simulate SCENARIO.json [options]"; lines after the first
                        ///< start with "       "
  std::string details;  ///< paragraphs after the options in --help
  /// Declares the options on `app`, bound to storage the returned action owns.
  std::function<Action(CLI::App& app)> configure;
};

struct CommandRegistrar {
  explicit CommandRegistrar(Command c);
};

/// Usage line(s) and details of a nested subcommand (e.g. `study merge`) for its --help.
void describe(CLI::App& app, const std::string& usage, const std::string& details);

/// Bounds for number(): none, > 0, >= 0.
enum class Bound { None, Positive, NonNegative };
/// A finite floating-point number (the whole text, no inf or nan), within `bound`.
CLI::Validator number(Bound bound = Bound::None);
/// A finite number (the whole text) in [lo, hi].
CLI::Validator number_in(double lo, double hi);
/// An integer (the whole text) in at_least..at_most (the default: what an int holds).
inline constexpr long kIntMax = 2147483647L;
CLI::Validator integer(long at_least, long at_most = kIntMax);
/// A name accepted by `parse` (a core `bool parse_X(const std::string&, X&)` function), so the
/// list of names stays in core; `expected` lists them for the message.
template <class T>
CLI::Validator parsed_by(bool (*parse)(const std::string&, T&), std::string expected) {
  return CLI::Validator(
      [parse, expected](std::string& s) -> std::string {
        T unused{};
        return parse(s, unused) ? std::string() : "expected " + expected + ", got \"" + s + "\"";
      },
      "");
}
/// One of `names`.
CLI::Validator one_of(std::vector<std::string> names);

/// What an output option names: a file (written atomically, its folder made), or a folder.
enum class OutputKind { File, Folder };
/// Checks and makes an output location before any work, so a typo costs no computation: for a
/// Folder, `path` is made (with its parents) and must be a folder; for a File, its folder is
/// made and `path` must not be a folder. Either way a file must be creatable in the folder
/// (a probe file is made and removed). Throws UsageError "OPTION: ... \"PATH\": why".
void prepare_output(const std::string& option, const std::string& path, OutputKind kind);
/// Throws UsageError "OPTION \"PATH\": expected a new file, got the input WHAT \"INPUT\"" if the
/// output `path` is the input file `input` (by any name), so a typo does not overwrite an input.
void refuse_input_as_output(const std::string& option, const std::string& path,
                            const std::string& input, const std::string& what);

/// Parses argv[1..] and runs the selected command; returns the exit status. Exceptions from
/// an action other than UsageError propagate (main reports them with status 1).
int dispatch(int argc, char** argv);

}  // namespace cdpr::cli
