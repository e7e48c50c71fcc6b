// The hand-out order of a study's runs (studies/src/study_schedule.cpp): longest first by an
// estimate from the scenario, deterministic for equal estimates.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <vector>

#include "study_internal.hpp"

namespace {

using cdpr::study::detail::estimated_run_cost;
using nlohmann::json;

json scenario(double dt, double t_end) {
  return {{"simulator", {{"dt_s", dt}, {"t_end_s", t_end}}}};
}

TEST(StudySchedule, CostIsStepsTimesRelativeCost) {
  // Steps are t_end / dt: halving the step or doubling the time doubles the estimate.
  const double c = estimated_run_cost(scenario(5e-5, 1.0));
  EXPECT_DOUBLE_EQ(c, 1.0 / 5e-5);
  EXPECT_DOUBLE_EQ(estimated_run_cost(scenario(2.5e-5, 1.0)), 2 * c);
  EXPECT_DOUBLE_EQ(estimated_run_cost(scenario(5e-5, 2.0)), 2 * c);
  // Without t_end_s the run is the trajectory's duration and a 0.5 s tail.
  json s = {{"trajectory", {{"duration_s", 1.5}}}, {"simulator", {{"dt_s", 5e-5}}}};
  EXPECT_DOUBLE_EQ(estimated_run_cost(s), 2.0 / 5e-5);
  // A catenary plant costs more per step than rigid cables.
  json cat = scenario(5e-5, 1.0);
  cat["plant"] = {{"cable_model", "catenary"}};
  EXPECT_GT(estimated_run_cost(cat), c);
  // Garbage is no crash: fields of the wrong type fall back to the defaults.
  EXPECT_GT(estimated_run_cost(json{{"simulator", "x"}, {"plant", 3}}), 0.0);
}

TEST(StudySchedule, LongestFirstTiesInIdOrder) {
  cdpr::study::Spec spec;
  const double dts[] = {5e-5, 1e-5, 5e-5, 2e-5, 1e-5};
  for (std::size_t k = 0; k < 5; ++k) {
    cdpr::study::Run r;
    r.id = k;
    r.scenario = scenario(dts[k], 1.0);
    spec.runs.push_back(r);
  }
  std::vector<std::size_t> ids = {0, 1, 2, 3, 4};
  cdpr::study::detail::order_longest_first(spec, ids);
  EXPECT_EQ(ids, (std::vector<std::size_t>{1, 4, 3, 0, 2}));
  // A subset (a resumed study's pending runs) is ordered the same way.
  std::vector<std::size_t> some = {4, 0, 3};
  cdpr::study::detail::order_longest_first(spec, some);
  EXPECT_EQ(some, (std::vector<std::size_t>{4, 3, 0}));
}

}  // namespace
