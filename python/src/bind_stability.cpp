// Linearised stability of a scenario (docs/MODEL.md §Stability), with the GIL released.
#include "cdpr/sim/stability.hpp"
#include "common.hpp"

namespace cdpr::python {

namespace {

StabilityOptions options_of(int poses, double rel_tol, double rate_min_hz, double rate_max_hz,
                            double gain_scale, int delay_samples) {
  if (poses < 1) throw std::invalid_argument("poses: expected an integer >= 1");
  StabilityOptions o;
  o.poses = poses;
  o.rel_tol = rel_tol;
  o.rate_min_hz = rate_min_hz;
  o.rate_max_hz = rate_max_hz;
  o.gain_scale = gain_scale;
  o.delay_samples = delay_samples;
  return o;
}

py::dict sampled_to_dict(const SampledAnalysis& a) {
  py::dict d;
  d["rate_hz"] = a.rate_hz;
  d["period_s"] = a.period_s;
  d["substeps"] = a.substeps;
  d["spectral_radius"] = a.spectral_radius;
  d["worst_pose"] = a.worst_pose;
  d["worst_t_s"] = a.worst_t_s;
  d["dominant_z"] = a.dominant.z;
  d["dominant_frequency_hz"] = a.dominant.frequency_hz;
  d["dominant_dof"] = dof_name(a.dominant.dof);
  return d;
}

}  // namespace

void bind_stability(py::module_& m) {
  m.def(
      "analyse_sampled",
      [](const Scenario& sc, double rate_hz, int poses, double gain_scale, int delay_samples) {
        const StabilityOptions o = options_of(poses, 0.01, 1.0, 1e6, gain_scale, delay_samples);
        SampledAnalysis a;
        {
          py::gil_scoped_release nogil;
          a = analyse_sampled(sc, rate_hz, o);
        }
        return sampled_to_dict(a);
      },
      py::arg("scenario"), py::arg("rate_hz"), py::arg("poses") = 9, py::arg("gain_scale") = 1.0,
      py::arg("delay_samples") = -1,
      "spectral radius of the zero-order-hold loop at rate_hz, worst over the frozen poses");
  m.def(
      "analyse_continuous",
      [](const Scenario& sc, int poses, double gain_scale) {
        const StabilityOptions o = options_of(poses, 0.01, 1.0, 1e6, gain_scale, -1);
        ContinuousAnalysis a;
        {
          py::gil_scoped_release nogil;
          a = analyse_continuous(sc, o);
        }
        py::dict d;
        d["eigenvalues"] = a.eigenvalues;
        d["max_real_part"] = a.max_real_part;
        d["rk4_max_step_s"] = a.rk4_max_step_s;
        d["worst_pose"] = a.worst_pose;
        return d;
      },
      py::arg("scenario"), py::arg("poses") = 9, py::arg("gain_scale") = 1.0);
  m.def(
      "min_stable_rate",
      [](const Scenario& sc, int poses, double rel_tol, double rate_min_hz, double rate_max_hz,
         double gain_scale, int delay_samples) {
        const StabilityOptions o =
            options_of(poses, rel_tol, rate_min_hz, rate_max_hz, gain_scale, delay_samples);
        RateBoundary b;
        {
          py::gil_scoped_release nogil;
          b = min_stable_rate(sc, o);
        }
        py::dict d;
        d["found"] = b.found;
        d["stable_at_max"] = b.stable_at_max;
        d["min_stable_rate_hz"] = b.min_stable_rate_hz;
        d["above"] = sampled_to_dict(b.above);
        d["below"] = sampled_to_dict(b.below);
        d["evaluations"] = b.evaluations;
        return d;
      },
      py::arg("scenario"), py::arg("poses") = 9, py::arg("rel_tol") = 0.01,
      py::arg("rate_min_hz") = 1.0, py::arg("rate_max_hz") = 1e6, py::arg("gain_scale") = 1.0,
      py::arg("delay_samples") = -1, "the lowest stable zero-order-hold rate (bisection)");
  m.def(
      "auto_gain_scale",
      [](const Scenario& sc, double rate_hz, double margin, int poses) {
        const StabilityOptions o = options_of(poses, 0.01, 1.0, 1e6, 1.0, -1);
        py::gil_scoped_release nogil;
        return auto_gain_scale(sc, rate_hz, margin, o);
      },
      py::arg("scenario"), py::arg("rate_hz"), py::arg("margin") = 2.0, py::arg("poses") = 9,
      "the gain scale of docs/MODEL.md §Stability for rate_hz and a gain margin");
}

}  // namespace cdpr::python
