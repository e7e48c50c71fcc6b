// A wrench switched on at start_s.
#include "cdpr/dynamics/disturbance.hpp"

namespace {
class StepDisturbance final : public cdpr::Disturbance {
 public:
  StepDisturbance(const cdpr::Vec6& a, double t0) : a_(a), t0_(t0) {}
  cdpr::Vec6 at(double t) const override { return t >= t0_ ? a_ : cdpr::Vec6::Zero(); }

 private:
  cdpr::Vec6 a_;
  double t0_;
};
}  // namespace

CDPR_REGISTER_BUILTIN(cdpr::DisturbanceRegistry, registry) {
  cdpr::DisturbanceEntry e;
  e.name = "step";
  e.description = "w_d = amplitude for t >= start_s, else 0";
  e.rank = 4;
  e.options = {
      {"amplitude", cdpr::OptionValue::of_vec6(cdpr::Vec6::Zero()), "wrench per DOF (N, N m)"},
      {"start_s", cdpr::OptionValue::of_number(0.0), "switch-on time (s)"}};
  e.make = [](const cdpr::OptionValues& o) -> std::unique_ptr<cdpr::Disturbance> {
    return std::make_unique<StepDisturbance>(o.vec6("amplitude"), o.number("start_s"));
  };
  registry.add(e);
}
