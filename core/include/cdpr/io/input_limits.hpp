// Limits and checks shared by every reader of an input file (JSON, CSV) and by the CLI's
// number options, so that a hostile input ends in a clear error naming the file, the field and
// the value instead of a crash, a hang or a silent reinterpretation. See docs/INPUT_LIMITS.md.
#pragma once

#include <cstdint>
#include <string>

namespace cdpr {

/// JSON files (robot, scenario, study spec, estimates): larger files are refused.
constexpr std::uintmax_t kMaxJsonFileBytes = 256ull << 20;  // 256 MiB
/// Arrays and objects nested deeper than this are refused before any recursive code runs
/// (the JSON library's dump and the readers recurse per level).
constexpr int kMaxJsonDepth = 64;
/// CSV inputs (trajectories, identification logs): a 1 kHz log of an hour with 60 columns is
/// about 4 GiB, so the CSV limit is larger than the JSON one.
constexpr std::uintmax_t kMaxCsvFileBytes = 8ull << 30;  // 8 GiB

/// Throws ConfigError "PATH: ..." if PATH exists but is no regular file (a FIFO, device or
/// folder could block or never end) or is larger than `max_bytes`. A missing PATH is left to
/// the caller's open.
void check_input_file(const std::string& path, std::uintmax_t max_bytes);

/// Strict number text: the whole token (no blanks, no second sign, no hex), finite. A leading
/// '+' is allowed. Returns false otherwise.
bool parse_finite_number(const std::string& text, double& value);

/// True if `s` is valid UTF-8 (file names are written into JSON outputs, which must be UTF-8).
bool is_valid_utf8(const std::string& s);

}  // namespace cdpr
