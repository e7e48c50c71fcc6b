// Hostile study specs and damaged journals (the tampered line is named by file and line).
#include "hostile.hpp"

namespace cdpr::hostile {

namespace {

// Runs a one-run study so that out/journal.jsonl exists, then replaces its line `line` (1-based;
// 0 appends) by `text`.
std::function<void(const fs::path&)> journal(int line, const std::string& text) {
  return [line, text](const fs::path& d) {
    files({{"spec.json", study()}})(d);
    const cdpr::test::CliResult r = cdpr::test::run_cdpr("study spec.json --out out --quiet", d);
    ASSERT_EQ(r.code, 0) << r.err;
    std::string j = cdpr::test::read_file(d / "out/journal.jsonl"), out;
    std::size_t pos = 0;
    for (int k = 1; pos < j.size(); ++k) {
      const std::size_t nl = j.find('\n', pos);
      out += (k == line ? text : j.substr(pos, nl - pos)) + "\n";
      pos = nl + 1;
    }
    if (line == 0) out += text + "\n";
    write(d / "out/journal.jsonl", out);
  };
}

}  // namespace

std::vector<Case> study_cases() {
  return {
      {"SpecNameDotDot",
       files({{"spec.json", study({{"name", ".."}})}}),
       "study spec.json",
       {"spec.json", "name", "\"..\""}},
      {"SpecNameSlash",
       files({{"spec.json", study({{"name", "a/b"}})}}),
       "study spec.json",
       {"spec.json", "name", "\"a/b\""}},
      {"SpecNameSpace",
       files({{"spec.json", study({{"name", "a b"}})}}),
       "study spec.json --list",
       {"spec.json", "name", "\"a b\""}},
      {"SpecNameHidden",
       files({{"spec.json", study({{"name", ".hidden"}})}}),
       "study spec.json --list",
       {"spec.json", "name", "\".hidden\""}},
      {"SpecNameLong",
       files({{"spec.json", study({{"name", std::string(101, 'n')}})}}),
       "study spec.json --list",
       {"spec.json", "name", std::string(101, 'n')}},
      {"SpecAxesOverflow",
       files({{"spec.json",
               study({{"axes", json::array({{{"path", "a"}, {"linspace", {0, 1, 100000}}},
                                            {{"path", "b"}, {"linspace", {0, 1, 100000}}},
                                            {{"path", "c"}, {"linspace", {0, 1, 100000}}},
                                            {{"path", "d"}, {"linspace", {0, 1, 100000}}}})}})}}),
       "study spec.json --list",
       {"spec.json", "axes", "more than 10000000 runs", "--force"}},
      {"SpecTooManyRuns",
       files({{"spec.json",
               study({{"axes", json::array({{{"path", "a"}, {"linspace", {0, 1, 4000}}},
                                            {{"path", "b"}, {"linspace", {0, 1, 4000}}}})}})}}),
       "study spec.json --list",
       {"spec.json", "axes", "10000000", "has 4000 values"}},
      {"SpecLinspaceCount",
       files({{"spec.json",
               study({{"axes", json::array({{{"path", "a"}, {"linspace", {0, 1, 1e7}}}})}})}}),
       "study spec.json --list",
       {"spec.json", "axes[0].linspace", "count"}},
      {"SpecLogMaxRunsNegative",
       files({{"spec.json", study({{"logs", {{"max_runs", -1}}}})}}),
       "study spec.json --list",
       {"spec.json", "logs.max_runs", "-1"}},
      {"SpecUnknownKey",
       files({{"spec.json", study({{"axis", json::array()}})}}),
       "study spec.json --list",
       {"spec.json", "axis", "unknown field"}},
      {"SpecAxisBadValue",
       files({{"spec.json", study({{"axes", json::array({{{"path", "simulator.t_end_s"},
                                                          {"values", {0.01, -5}}}})}})}}),
       "study spec.json --list",
       {"spec.json", "t_end_s", "-5", "run 1"}},
      {"JournalRunIdString",
       journal(0, R"({"run_id": "abc", "status": "ok"})"),
       "study spec.json --out out --quiet",
       {"journal.jsonl", "line"}},
      {"JournalRunIdMissing",
       journal(0, R"({"status": "ok"})"),
       "study spec.json --out out --quiet",
       {"journal.jsonl", "line"}},
      {"JournalRunIdNegative",
       journal(0, R"({"run_id": -3})"),
       "study spec.json --out out --quiet",
       {"journal.jsonl", "line"}},
      {"JournalHeaderNumber",
       journal(1, R"({"spec_hash": 5})"),
       "study spec.json --out out --quiet",
       {"journal.jsonl", "line"}},
      {"JournalHeaderArray",
       journal(1, "[1, 2]"),
       "study spec.json --out out --quiet",
       {"journal.jsonl", "line"}},
  };
}

}  // namespace cdpr::hostile
