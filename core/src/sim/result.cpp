#include "cdpr/sim/result.hpp"

namespace cdpr {

const char* to_string(RunStatus s) { return s == RunStatus::Ok ? "ok" : "diverged"; }

}  // namespace cdpr
