// A workspace PID controller defined outside the library, registered at run time.
#pragma once

namespace example {

/// Adds the "pid" entry to cdpr::controller_registry(). Call once, in main(), before any
/// scenario or study is loaded (registries are read-only once threads run).
void register_pid_controller();

}  // namespace example
