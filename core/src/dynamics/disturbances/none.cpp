// No disturbance (the paper's simulations).
#include "cdpr/dynamics/disturbance.hpp"

namespace {
class NoDisturbance final : public cdpr::Disturbance {
 public:
  cdpr::Vec6 at(double) const override { return cdpr::Vec6::Zero(); }
};
}  // namespace

CDPR_REGISTER_BUILTIN(cdpr::DisturbanceRegistry, registry) {
  cdpr::DisturbanceEntry e;
  e.name = "none";
  e.description = "w_d = 0";
  e.rank = 1;
  e.make = [](const cdpr::OptionValues&) -> std::unique_ptr<cdpr::Disturbance> {
    return std::make_unique<NoDisturbance>();
  };
  registry.add(e);
}
