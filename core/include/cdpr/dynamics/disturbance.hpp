// Disturbance wrenches w_d(t) on the platform (world frame, N and N m): the F_D, tau_D of paper
// eqs. 8-9. Each profile is an entry of the disturbance registry, one file each in
// core/src/dynamics/disturbances/. No JSON here.
#pragma once

#include <memory>
#include <string>

#include "cdpr/model/types.hpp"
#include "cdpr/registry/registry.hpp"

namespace cdpr {

/// A disturbance profile. at() is called at every RK4 stage: no allocation, no throw.
/// Immutable after construction (a stochastic profile draws its randomness up front from
/// the seed), so it is reproducible and may be shared read-only.
class Disturbance {
 public:
  virtual ~Disturbance() = default;
  virtual Vec6 at(double t_s) const = 0;
};

/// Which disturbance a plant carries: a registry name and its options.
struct DisturbanceSpec {
  std::string type = "none";
  OptionValues options;  ///< empty: the entry's defaults
};

struct DisturbanceEntry : EntryInfo {
  std::unique_ptr<Disturbance> (*make)(const OptionValues& options) = nullptr;
};
using DisturbanceRegistry = Registry<DisturbanceEntry>;
/// Built-ins: none, constant, sine, step, random. Common option: seed (integer >= 0).
DisturbanceRegistry& disturbance_registry();

/// Builds spec.type with spec.options over the entry's defaults. Throws ConfigError.
std::unique_ptr<Disturbance> make_disturbance(const DisturbanceSpec& spec);

}  // namespace cdpr
