// A constant wrench from t = 0.
#include "cdpr/dynamics/disturbance.hpp"

namespace {
class ConstantDisturbance final : public cdpr::Disturbance {
 public:
  explicit ConstantDisturbance(const cdpr::Vec6& a) : a_(a) {}
  cdpr::Vec6 at(double) const override { return a_; }

 private:
  cdpr::Vec6 a_;
};
}  // namespace

CDPR_REGISTER_BUILTIN(cdpr::DisturbanceRegistry, registry) {
  cdpr::DisturbanceEntry e;
  e.name = "constant";
  e.description = "w_d = amplitude";
  e.rank = 2;
  e.options = {
      {"amplitude", cdpr::OptionValue::of_vec6(cdpr::Vec6::Zero()), "wrench per DOF (N, N m)"}};
  e.make = [](const cdpr::OptionValues& o) -> std::unique_ptr<cdpr::Disturbance> {
    return std::make_unique<ConstantDisturbance>(o.vec6("amplitude"));
  };
  registry.add(e);
}
