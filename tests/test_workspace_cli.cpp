// `cdpr workspace`: the --metrics columns, the total-orientation and volume modes, and bad input
// (an error naming the option, exit code 2, nothing written).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "cli_util.hpp"

namespace cdpr {
namespace {

namespace fs = std::filesystem;
using test::CliResult;
using test::read_file;
using test::run_cdpr;

const std::string kRobot = std::string(CDPR_SOURCE_DIR) + "/studies/robots/kntu_cdrpm.json";

class WorkspaceCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::process_temp_path("cdpr_ws_cli2");
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

void expect_usage_error(const CliResult& r, const std::string& needle) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(WorkspaceCli, MetricsColumnsOnlyWhenAsked) {
  const CliResult plain = run_cdpr("workspace '" + kRobot + "' --n 2,2,2 --out a.csv", dir_);
  ASSERT_EQ(plain.code, 0) << plain.err;
  const CliResult m = run_cdpr("workspace '" + kRobot + "' --n 2,2,2 --metrics --out b.csv", dir_);
  ASSERT_EQ(m.code, 0) << m.err;
  const std::string a = read_file(dir_ / "a.csv"), b = read_file(dir_ / "b.csv");
  EXPECT_EQ(a.substr(0, a.find('\n')),
            "x_m,y_m,z_m,rx_rad,ry_rad,rz_rad,full_rank,wrench_closure,feasible,margin_N");
  EXPECT_EQ(b.substr(0, b.find('\n')),
            "x_m,y_m,z_m,rx_rad,ry_rad,rz_rad,full_rank,wrench_closure,feasible,margin_N,"
            "lengths_ok,interference,cable_cable,cable_platform,capacity_margin_N,"
            "tension_factor,cond_W");
  // The old columns are the same with and without the new ones.
  std::size_t pa = a.find('\n') + 1, pb = b.find('\n') + 1;
  for (int row = 0; row < 8; ++row) {
    const std::string la = a.substr(pa, a.find('\n', pa) - pa);
    const std::string lb = b.substr(pb, b.find('\n', pb) - pb);
    EXPECT_EQ(lb.rfind(la + ",", 0), 0u) << la << " vs " << lb;
    pa = a.find('\n', pa) + 1;
    pb = b.find('\n', pb) + 1;
  }
}

TEST_F(WorkspaceCli, TotalOrientationAndVolumeModes) {
  const CliResult t = run_cdpr("workspace '" + kRobot +
                                   "' --mode total-orientation --n 3,3,1 --cone-angle 0.2 "
                                   "--cone-level 0 --out t.csv",
                               dir_);
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("25 rotations"), std::string::npos) << t.out;  // 1 + 12 x 2
  const CliResult v = run_cdpr(
      "workspace '" + kRobot + "' --mode volume --resolution 0.1 --ray-level 1 --out v.csv", dir_);
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_NE(v.out.find("grid volume"), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("ray volume"), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("surface"), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("42 rays"), std::string::npos) << v.out;
  const std::string csv = read_file(dir_ / "v.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 43);
}

TEST_F(WorkspaceCli, BadInputNamesTheOption) {
  const std::string ws = "workspace '" + kRobot + "' --out x.csv ";
  expect_usage_error(run_cdpr(ws + "--mode total-orientation --cone-angle -0.1", dir_),
                     "--cone-angle: expected a number >= 0, got \"-0.1\"");
  expect_usage_error(run_cdpr(ws + "--mode volume --resolution 0", dir_),
                     "--resolution: expected a number > 0, got \"0\"");
  expect_usage_error(run_cdpr(ws + "--mode volume --resolution -1", dir_), "--resolution");
  expect_usage_error(run_cdpr(ws + "--mode volume --start 0.99,1.99,0.49", dir_),
                     "--start: expected a feasible position inside --lo, --hi, got 0.99,1.99,0.49");
  expect_usage_error(run_cdpr(ws + "--mode volume --resolution 0.0001", dir_),
                     "--resolution: expected at most 1e7 grid cells");
  expect_usage_error(run_cdpr(ws + "--char-length 0", dir_), "--char-length");
  expect_usage_error(run_cdpr(ws + "--cone-level 9", dir_), "--cone-level");
  expect_usage_error(run_cdpr(ws + "--mode bogus", dir_), "--mode");
  EXPECT_FALSE(fs::exists(dir_ / "x.csv"));
}

}  // namespace
}  // namespace cdpr
