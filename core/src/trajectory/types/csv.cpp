// A sampled path from a CSV file (columns and interpolation: load_csv_trajectory).
#include "cdpr/trajectory/trajectory.hpp"

CDPR_REGISTER_BUILTIN(cdpr::TrajectoryRegistry, registry) {
  using cdpr::OptionValue;
  cdpr::TrajectoryEntry e;
  e.name = "csv";
  e.description = "samples t, x, y, z, qw, qx, qy, qz (+ optional derivatives) from a CSV file";
  e.rank = 4;
  e.options = {
      {"path", OptionValue::of_text("", cdpr::OptionKind::Path),
       "the CSV file, relative to the referring file", true},
      {"smoothing_s3", OptionValue::of_number(0.0),
       "smoothing-spline lambda (s^3), 0: interpolating spline"},
  };
  e.make = [](const cdpr::OptionValues& o) {
    const double smoothing = o.number("smoothing_s3");
    if (smoothing < 0.0)
      throw cdpr::OptionError("smoothing_s3", "expected a smoothing parameter >= 0, got " +
                                                  cdpr::format_shortest(smoothing));
    try {
      return cdpr::load_csv_trajectory(o.text("path"), smoothing);
    } catch (const cdpr::OptionError&) {
      throw;
    } catch (const cdpr::ConfigError& err) {
      throw cdpr::OptionError("path", err.what());  // keeps the CSV's "file: row: column: problem"
    }
  };
  registry.add(e);
}
