// A sinusoidal wrench, in phase on every DOF.
#include <cmath>

#include "cdpr/dynamics/disturbance.hpp"

namespace {
class SineDisturbance final : public cdpr::Disturbance {
 public:
  SineDisturbance(const cdpr::Vec6& a, double f) : a_(a), f_(f) {}
  cdpr::Vec6 at(double t) const override { return a_ * std::sin(2.0 * M_PI * f_ * t); }

 private:
  cdpr::Vec6 a_;
  double f_;
};
}  // namespace

CDPR_REGISTER_BUILTIN(cdpr::DisturbanceRegistry, registry) {
  cdpr::DisturbanceEntry e;
  e.name = "sine";
  e.description = "w_d = amplitude sin(2 pi f t)";
  e.rank = 3;
  e.options = {
      {"amplitude", cdpr::OptionValue::of_vec6(cdpr::Vec6::Zero()), "peak per DOF (N, N m)"},
      {"frequency_hz", cdpr::OptionValue::of_number(1.0), "f (Hz)"}};
  e.make = [](const cdpr::OptionValues& o) -> std::unique_ptr<cdpr::Disturbance> {
    return std::make_unique<SineDisturbance>(o.vec6("amplitude"), o.number("frequency_hz"));
  };
  registry.add(e);
}
