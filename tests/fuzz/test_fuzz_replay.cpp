// Replays the fuzz targets (fuzz_targets.hpp) on the seed corpus and on every saved regression
// input, without libFuzzer: a target aborts on a finding, so a reader that crashes again on an
// input that once crashed it fails this test (and, in the sanitizer build, any sanitizer report
// does).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <string>
#include <vector>

#include "fuzz_targets.hpp"

namespace fs = std::filesystem;

namespace cdpr::fuzz {
// gtest prints a parameter in the test's listing; the reader's name instead of its bytes.
void PrintTo(const TargetInfo& t, std::ostream* os) { *os << t.name; }
}  // namespace cdpr::fuzz

namespace {

std::vector<fs::path> inputs(const std::string& kind, const std::string& target) {
  std::vector<fs::path> out;
  const fs::path dir = fs::path(CDPR_FUZZ_DIR) / kind / target;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "README.md") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

int replay(const cdpr::fuzz::TargetInfo& t, const std::vector<fs::path>& files) {
  int n = 0;
  for (const fs::path& p : files) {
    std::ifstream in(p, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    SCOPED_TRACE(p.string());
    t.run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    ++n;
  }
  return n;
}

class FuzzReplay : public ::testing::TestWithParam<cdpr::fuzz::TargetInfo> {};

TEST_P(FuzzReplay, SeedCorpus) {
  // The seeds are what scripts/fuzz.sh starts from; an empty folder would fuzz from nothing.
  EXPECT_GE(replay(GetParam(), inputs("corpus", GetParam().name)), 3);
}

TEST_P(FuzzReplay, Regressions) {
  const auto files = inputs("regressions", GetParam().name);
  if (files.empty()) GTEST_SKIP() << "no saved findings for this reader";
  replay(GetParam(), files);
}

INSTANTIATE_TEST_SUITE_P(Readers, FuzzReplay, ::testing::ValuesIn(cdpr::fuzz::targets()),
                         [](const auto& tp) { return std::string(tp.param.name); });

}  // namespace
