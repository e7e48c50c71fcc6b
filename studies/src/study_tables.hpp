// Output tables of a study: runs.csv, the norms and ratio summaries (CSV, JSON, Markdown),
// the paper's claims table and REPORT.md. Everything here is a pure function of the spec and
// the journal records, formatted with fixed precision, so it is byte-identical across thread
// counts and resumes.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cdpr/io/json_view.hpp"
#include "cdpr/studies/study.hpp"

namespace cdpr::study {

void write_tables(const Spec& spec, const std::map<std::size_t, nlohmann::json>& records,
                  const std::string& out_dir);

/// One line per finished run that ended badly (diverged, limit_cycle or failed), in run order:
/// "run <id> (<axis> = <value>, ...): <why_in_words>", the bounds from each run's
/// simulator.divergence. Empty when every run is clean.
std::vector<std::string> bad_run_lines(const Spec& spec,
                                       const std::map<std::size_t, nlohmann::json>& records);
/// Prints bad_run_lines on stderr, at most `cap` of them and then "and N more".
void print_bad_runs(const Spec& spec, const std::map<std::size_t, nlohmann::json>& records,
                    std::size_t cap = 20);

}  // namespace cdpr::study
