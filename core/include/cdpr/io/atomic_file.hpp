// Result files are replaced atomically: never half-written, never lost on a crash.
#pragma once

#include <stdexcept>
#include <string>

namespace cdpr {

/// A file could not be written (ENOSPC, EFBIG, EIO, ...): the message names the file and the
/// system's error text. Distinct from bad input so that callers (the study runner) can treat an
/// output that did not reach the disk as "not done" rather than as a failed run.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes `content` to `path`: a temporary file `path.tmp.<pid>` in the same folder, fsync'd,
/// then renamed over `path` and the folder fsync'd, so after a crash the file is either the old
/// or the new one. Creates the folder if needed. Throws WriteError naming the file and the
/// error on any failure (the temporary file is removed then; only a kill can leave one behind).
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace cdpr
