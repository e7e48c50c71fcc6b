// "Your robot in ten minutes": what a first-time user meets. Where a study writes without
// --out, progress on a terminal and in a log file, cables named one way, the lost motion of a
// rank-deficient layout in words, and workspace defaults taken from the robot file.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_util.hpp"

namespace fs = std::filesystem;
using cdpr::test::read_file;
using cdpr::test::run_cdpr;

namespace {

class TenMinutesTest : public cdpr::test::TempDirTest {
 protected:
  TenMinutesTest() : TempDirTest("ten_minutes_") {}
};

// A study without --out writes into ./cdpr-out/<name>/ of the working directory, never into a
// results/ folder there.
TEST_F(TenMinutesTest, StudyWithoutOutWritesIntoCdprOut) {
  cdpr::test::write_small_study(dir_ / "spec.json",
                                R"([{"path": "controller.type", "values": ["joint"]}])", "first");
  const auto r = run_cdpr("study spec.json --threads 1", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "cdpr-out" / "first" / "runs.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "cdpr-out" / "first" / "journal.jsonl"));
  EXPECT_FALSE(fs::exists(dir_ / "results"));
  EXPECT_NE(r.err.find("cdpr-out/first"), std::string::npos) << r.err;
}

}  // namespace
