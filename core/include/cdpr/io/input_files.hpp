// Which files a load read, by content: the identity of a study's inputs (docs/CLI.md, the study
// paragraphs).
//
// Every reader of an input file (JSON, trajectory CSV, identification log) goes through
// check_input_file (cdpr/io/input_limits.hpp), which notes the file in the InputLog active on
// the calling thread, if any. A study opens one around the check of its runs, so a robot file,
// a trajectory CSV or an estimates file that a scenario names enters the study's identity by its
// SHA-256, not by its name: an edited robot file is another study.
#pragma once

#include <map>
#include <string>
#include <string_view>

namespace cdpr {

struct InputFile {
  std::string path;      ///< as the reader was given it (relative to the working directory)
  std::string resolved;  ///< absolute, with symbolic links resolved
  std::string sha256;    ///< of the content, 64 hex digits
};

/// Notes the input files read on this thread while it is alive (nested logs: the innermost).
/// Each file is hashed once per log, at its first read.
class InputLog {
 public:
  InputLog();
  ~InputLog();
  InputLog(const InputLog&) = delete;
  InputLog& operator=(const InputLog&) = delete;
  /// By resolved path.
  const std::map<std::string, InputFile>& files() const { return files_; }
  /// Adds another log's files (the per-thread logs of a parallel load).
  void merge(const InputLog& other);

 private:
  friend void note_input_file(const std::string& path);
  std::map<std::string, InputFile> files_;
  InputLog* outer_;
};

/// Called by check_input_file: hashes `path` into the active log. No-op without a log or for a
/// file that does not exist (the reader's open reports that). Throws ConfigError if the file
/// cannot be read.
void note_input_file(const std::string& path);

/// SHA-256 (FIPS 180-4) of `data`, as 64 lower-case hex digits.
std::string sha256_hex(std::string_view data);
/// SHA-256 of a file's content; throws ConfigError "PATH: cannot read file" on failure.
std::string sha256_file(const std::string& path);

}  // namespace cdpr
