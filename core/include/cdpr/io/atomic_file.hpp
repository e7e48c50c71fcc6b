// Result files are replaced atomically: never half-written, never lost on a crash.
#pragma once

#include <string>

namespace cdpr {

/// Writes `content` to `path`: a temporary file in the same folder, fsync'd, then renamed over
/// `path` and the folder fsync'd, so after a crash the file is either the old or the new one.
/// Creates the folder if needed. Throws std::runtime_error naming the file on failure.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace cdpr
