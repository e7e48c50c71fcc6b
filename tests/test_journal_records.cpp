// Every journal record is checked against the record schema on read (studies/src/
// study_journal.cpp): a field of the wrong type, a finished run without metrics, a run id outside
// the spec or recorded twice are errors naming the journal, the line and the field; --repair
// drops exactly those lines, says why, and the next invocation redoes their runs, with tables
// byte-identical to an undamaged study's.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.hpp"

namespace {

namespace fs = std::filesystem;
using cdpr::test::read_file;
using cdpr::test::run_cdpr;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

void write_lines(const fs::path& p, const std::vector<std::string>& lines) {
  std::ofstream out(p, std::ios::trunc);
  for (const auto& l : lines) out << l << "\n";
}

struct Damage {
  const char* what;
  // From the journal's lines (header first, then one record per run), the damaged lines.
  std::vector<std::string> (*apply)(std::vector<std::string>);
  const char* message;  ///< expected in the error, after "journal.jsonl:<line>: "
};

std::string replace_first(std::string s, const std::string& re, const std::string& by) {
  return std::regex_replace(s, std::regex(re), by, std::regex_constants::format_first_only);
}

const Damage kDamages[] = {
    {"a metric of the wrong type",
     [](std::vector<std::string> l) {
       l[1] = replace_first(l[1], R"("x_m":[-0-9.e]+)", R"("x_m":"abc")");
       return l;
     },
     "metrics.max.x_m: expected a number, got \"abc\""},  // "max" sorts first
    {"a status of the wrong type",
     [](std::vector<std::string> l) {
       // The record's own status is its last key (nlohmann sorts them); metrics has one too.
       l[2] = replace_first(l[2], R"(,"status":"ok"\}$)", R"(,"status":5})");
       return l;
     },
     "status: expected \"ok\", \"diverged\" or \"failed\", got 5"},
    {"a stability of the wrong type",
     [](std::vector<std::string> l) {
       l[1] = replace_first(l[1], R"("stability":\{[^}]*\})", R"("stability":"stable")");
       return l;
     },
     "metrics.stability: expected an object, got \"stable\""},
    {"null metrics",
     [](std::vector<std::string> l) {
       l[2] = replace_first(l[2], R"("metrics":\{.*\}\}?,"run_id")", R"("metrics":null,"run_id")");
       return l;
     },
     "metrics: expected an object, got null"},
    {"a duplicated run",
     [](std::vector<std::string> l) {
       l.push_back(l[1]);
       return l;
     },
     "is already recorded on line 2 (a duplicate)"},
    {"a run outside the spec",
     [](std::vector<std::string> l) {
       l.push_back(replace_first(l[1], R"("run_id":\d+)", R"("run_id":7)"));
       return l;
     },
     "run_id: 7 is not a run of the spec (it has runs 0 to 3 - 1)"},
};

TEST(JournalRecords, InvalidRecordsAreNamedAndRepaired) {
  const fs::path dir = cdpr::test::process_temp_path("journal_records");
  fs::remove_all(dir);
  fs::create_directories(dir);
  cdpr::test::write_small_study(
      dir / "spec.json",
      R"([{"path": "controller.type", "values": ["joint", "idc", "integrated"]}])", "records");
  auto r = run_cdpr("study spec.json --out good --threads 1", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string journal = read_file(dir / "good" / "journal.jsonl");
  const std::string norms = read_file(dir / "good" / "norms.csv");
  const std::vector<std::string> lines = lines_of(journal);
  ASSERT_EQ(lines.size(), 4u);  // header + 3 runs

  for (const Damage& d : kDamages) {
    SCOPED_TRACE(d.what);
    const fs::path out = dir / "damaged";
    fs::remove_all(out);
    fs::copy(dir / "good", out, fs::copy_options::recursive);
    const std::vector<std::string> bad = d.apply(lines);
    ASSERT_NE(bad, lines) << "the damage did not apply";
    write_lines(out / "journal.jsonl", bad);
    r = run_cdpr("study spec.json --out damaged --threads 1", dir);
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("journal.jsonl:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(d.message), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--repair"), std::string::npos) << r.err;
    // --repair drops the damaged lines and says why; the rerun redoes their runs.
    r = run_cdpr("study spec.json --out damaged --threads 1 --repair", dir);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("dropped 1 line"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(d.message), std::string::npos) << r.err;
    r = run_cdpr("study spec.json --out damaged --threads 1", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(read_file(out / "norms.csv"), norms);
    EXPECT_EQ(lines_of(read_file(out / "journal.jsonl")).size(), 4u);
  }
}

TEST(JournalRecords, AJournalThatIsAFolderIsRefused) {
  const fs::path dir = cdpr::test::process_temp_path("journal_folder");
  fs::remove_all(dir);
  fs::create_directories(dir / "out" / "journal.jsonl");
  cdpr::test::write_small_study(dir / "spec.json",
                                R"([{"path": "controller.type", "values": ["idc"]}])", "folder");
  const auto r = run_cdpr("study spec.json --out out --threads 1", dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("journal.jsonl: not a regular file"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

}  // namespace
