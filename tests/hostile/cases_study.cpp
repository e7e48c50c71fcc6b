// Hostile study specs and damaged journals (the tampered line is named by file and line).
#include <regex>
#include <sstream>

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

// Runs the one-run study, then passes the journal's lines (header, record) to `edit`, which
// returns the damaged lines written back.
std::function<void(const fs::path&)> journal_lines(
    std::function<std::vector<std::string>(std::vector<std::string>)> edit) {
  return [edit](const fs::path& d) {
    files({{"spec.json", study()}})(d);
    const cdpr::test::CliResult r = cdpr::test::run_cdpr("study spec.json --out out --quiet", d);
    ASSERT_EQ(r.code, 0) << r.err;
    std::vector<std::string> lines;
    std::istringstream in(cdpr::test::read_file(d / "out/journal.jsonl"));
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    ASSERT_EQ(lines.size(), 2u);
    std::string out;
    for (const std::string& l : edit(lines)) out += l + "\n";
    write(d / "out/journal.jsonl", out);
  };
}

// The journal with `re` replaced by `by` (first match) on line `line` (1: the header).
std::function<void(const fs::path&)> journal_edit(int line, const std::string& re,
                                                  const std::string& by) {
  return journal_lines([=](std::vector<std::string> l) {
    std::string& s = l[static_cast<std::size_t>(line - 1)];
    const std::string before = s;
    s = std::regex_replace(s, std::regex(re), by, std::regex_constants::format_first_only);
    EXPECT_NE(s, before) << "the damage " << re << " did not apply";
    return l;
  });
}

}  // namespace

std::vector<Case> study_cases() {
  const std::string kStudy = "study spec.json --out out --quiet";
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
      {"JournalNotJson", journal(0, "not json"), kStudy, {"journal.jsonl:3", "not valid JSON"}},
      {"JournalArrayLine", journal(0, "[1, 2]"), kStudy, {"journal.jsonl:3", "not a JSON object"}},
      {"JournalNullLine", journal(0, "null"), kStudy, {"journal.jsonl:3", "not a JSON object"}},
      {"JournalRunIdFraction",
       journal(0, R"({"run_id": 0.5})"),
       kStudy,
       {"journal.jsonl:3", "run_id: expected an integer in 0..0", "0.5"}},
      {"JournalRunIdHuge",
       journal(0, R"({"run_id": 1e20})"),
       kStudy,
       {"journal.jsonl:3", "run_id: expected an integer"}},
      {"JournalRunIdOutsideSpec",
       journal_lines([](std::vector<std::string> l) {
         l.push_back(std::regex_replace(l[1], std::regex(R"("run_id":0)"), R"("run_id":7)"));
         return l;
       }),
       kStudy,
       {"journal.jsonl:3", "run_id: 7 is not a run of the spec"}},
      {"JournalDuplicateRun",
       journal_lines([](std::vector<std::string> l) {
         l.push_back(l[1]);
         return l;
       }),
       kStudy,
       {"journal.jsonl:3", "already recorded on line 2"}},
      {"JournalSecondHeader",
       journal_lines([](std::vector<std::string> l) {
         l.push_back(l[0]);
         return l;
       }),
       kStudy,
       {"journal.jsonl:3", "a second header"}},
      {"JournalMetricsNull",
       journal_edit(2, R"("metrics":\{.*\}\}?,"run_id")", R"("metrics":null,"run_id")"),
       kStudy,
       {"journal.jsonl:2", "metrics: expected an object, got null"}},
      {"JournalMetricString",
       journal_edit(2, R"("x_m":[-0-9.e]+)", R"("x_m":"abc")"),
       kStudy,
       {"journal.jsonl:2", "metrics.max.x_m", "\"abc\""}},
      {"JournalStatusNumber",
       journal_edit(2, R"(,"status":"ok"\}$)", R"(,"status":5})"),
       kStudy,
       {"journal.jsonl:2", "status", "got 5"}},
      {"JournalStatusUnknown",
       journal_edit(2, R"(,"status":"ok"\}$)", R"(,"status":"weird"})"),
       kStudy,
       {"journal.jsonl:2", "status", "\"weird\""}},
      {"JournalStabilityString",
       journal_edit(2, R"("stability":\{[^}]*\})", R"("stability":"stable")"),
       kStudy,
       {"journal.jsonl:2", "metrics.stability: expected an object"}},
      {"JournalScenarioHashNumber",
       journal_edit(2, R"("hash":"[^"]*")", R"("hash":7)"),
       kStudy,
       {"journal.jsonl:2", "no scenario hash"}},
      {"JournalFailedWithoutError",
       journal_edit(2, R"(,"status":"ok"\}$)", R"(,"status":"failed"})"),
       kStudy,
       {"journal.jsonl:2", "error: expected the failed run's message"}},
      {"JournalHeaderRuns",
       journal_edit(1, R"("runs":1)", R"("runs":2)"),
       kStudy,
       {"journal.jsonl:1", "header is damaged", "runs: 2, but the spec has 1", "--fresh"}},
      {"JournalHeaderInputsObject",
       journal_edit(1, R"("inputs":\[[^\]]*\])", R"("inputs":{})"),
       kStudy,
       {"journal.jsonl:1", "inputs: expected an array"}},
      {"JournalHeaderInputNumber",
       journal_edit(1, R"("inputs":\[)", R"("inputs":[5,)"),
       kStudy,
       {"journal.jsonl:1", "inputs[0]: expected an object, got 5"}},
      {"JournalHeaderShaNumber",
       journal_edit(1, R"("sha256":"[^"]*")", R"("sha256":7)"),
       kStudy,
       {"journal.jsonl:1", "inputs[0].sha256: expected a string, got 7"}},
      {"JournalOtherSpec",
       journal_edit(1, R"("spec_hash":"[^"]*")", R"("spec_hash":"0123")"),
       kStudy,
       {"journal.jsonl", "another version of the spec", "--fresh"}},
      {"JournalInputEdited",
       [](const fs::path& d) {
         journal_lines([](std::vector<std::string> l) { return l; })(d);  // undamaged
         const json r = robot();
         json edited = r;
         edited["platform"]["mass_kg"] = r["platform"]["mass_kg"].get<double>() * 1.01;
         write(d / "robot.json", edited.dump(2));
       },
       kStudy,
       {"journal.jsonl", "robot.json changed", "--fresh"}},
      {"JournalIsFolder",
       [](const fs::path& d) {
         files({{"spec.json", study()}})(d);
         fs::create_directories(d / "out" / "journal.jsonl");
       },
       kStudy,
       {"journal.jsonl: not a regular file"}},
      {"JournalIsFolderRepair",
       [](const fs::path& d) {
         files({{"spec.json", study()}})(d);
         fs::create_directories(d / "out" / "journal.jsonl");
       },
       kStudy + " --repair",
       {"journal.jsonl: not a regular file"}},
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
