// What the library was built from, for study manifests.
#pragma once

namespace cdpr {

/// The git commit the library was built from (40 hex digits, "-dirty" if the work tree had
/// uncommitted changes, "unknown" outside a git checkout). Generated at build time into one
/// source file, so a new commit recompiles that file only.
const char* build_git_commit();

}  // namespace cdpr
