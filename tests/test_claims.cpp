// The thresholds of the paper's claims table (studies/src/study_claims.hpp): each verdict just
// above and just below its threshold, the paper's numbers being < 4 µm, < 4e-5 deg, 80 % less
// error than IDC, and for the joint-space PD "about" 1.5 mm and 0.35e-3 deg (a factor of 2).
#include <gtest/gtest.h>

#include <cmath>

#include "study_claims.hpp"

namespace cdpr::study::verdicts {
namespace {

TEST(Claims, PositionBelowFourMicrometres) {
  EXPECT_TRUE(position_holds(0.0));
  EXPECT_TRUE(position_holds(3.99e-6));
  EXPECT_TRUE(position_holds(std::nextafter(4e-6, 0.0)));
  EXPECT_FALSE(position_holds(4e-6));  // "< 4 µm" is strict
  EXPECT_FALSE(position_holds(4.01e-6));
  EXPECT_FALSE(position_holds(4e-3));  // 4 mm: a unit slip (mm for µm) must not pass
  EXPECT_FALSE(position_holds(NAN));
}

TEST(Claims, RotationBelowFourHundredThousandthsOfADegree) {
  EXPECT_TRUE(rotation_holds(3.99e-5));
  EXPECT_TRUE(rotation_holds(std::nextafter(4e-5, 0.0)));
  EXPECT_FALSE(rotation_holds(4e-5));
  EXPECT_FALSE(rotation_holds(4.01e-5));
  // The norm is in degrees: 4e-5 rad = 2.3e-3 deg must fail.
  EXPECT_FALSE(rotation_holds(4e-5 * 180.0 / M_PI));
  EXPECT_FALSE(rotation_holds(NAN));
}

TEST(Claims, TensionsPositive) {
  EXPECT_TRUE(tensions_positive(1e-9));
  EXPECT_FALSE(tensions_positive(0.0));
  EXPECT_FALSE(tensions_positive(-1e-9));
}

TEST(Claims, EightyPercentBelowIdc) {
  EXPECT_DOUBLE_EQ(reduction_percent(1.0, 4.0), 75.0);
  EXPECT_DOUBLE_EQ(reduction_percent(0.0, 4.0), 100.0);
  EXPECT_DOUBLE_EQ(reduction_percent(8.0, 4.0), -100.0);
  // Ratio 0.199 (80.1 % less) holds, 0.201 (79.9 %) does not, whatever the scale.
  for (const double idc : {1e-6, 1.0, 3e4}) {
    EXPECT_TRUE(reduction_holds(0.199 * idc, idc)) << idc;
    EXPECT_FALSE(reduction_holds(0.201 * idc, idc)) << idc;
    EXPECT_TRUE(reduction_holds(0.0, idc)) << idc;
    EXPECT_FALSE(reduction_holds(idc, idc)) << idc;
  }
  // Exactly 80 %: the paper's "80 % less" is met (>=).
  EXPECT_TRUE(reduction_holds(1.0, 5.0));
  EXPECT_FALSE(reduction_holds(NAN, 1.0));
}

TEST(Claims, JointSpaceAboutTheCitedValues) {
  // Within a factor of 2 of 1.5 mm: (0.75 mm, 3 mm), exclusive.
  EXPECT_TRUE(joint_position_about(1.5e-3));
  EXPECT_TRUE(joint_position_about(0.76e-3));
  EXPECT_FALSE(joint_position_about(0.74e-3));
  EXPECT_TRUE(joint_position_about(2.99e-3));
  EXPECT_FALSE(joint_position_about(3.01e-3));
  EXPECT_FALSE(joint_position_about(0.75e-3));
  EXPECT_FALSE(joint_position_about(3e-3));
  // Within a factor of 2 of 0.35e-3 deg: (0.175e-3, 0.7e-3).
  EXPECT_TRUE(joint_rotation_about(0.35e-3));
  EXPECT_TRUE(joint_rotation_about(0.176e-3));
  EXPECT_FALSE(joint_rotation_about(0.174e-3));
  EXPECT_TRUE(joint_rotation_about(0.699e-3));
  EXPECT_FALSE(joint_rotation_about(0.701e-3));
}

}  // namespace
}  // namespace cdpr::study::verdicts
