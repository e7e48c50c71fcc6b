// `cdpr robot import --from caspr`: every shipped import validates, a small CASPR model
// (tests/data/caspr/MACARM, copied from CASPR) imports with the cable lengths its own XML numbers
// give, and a model of two links is refused with the reason.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "cdpr/io/robot_json.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cli_util.hpp"

namespace cdpr {
namespace {

namespace fs = std::filesystem;
using test::run_cdpr;

const fs::path kData = fs::path(CDPR_TEST_DATA_DIR) / "caspr";

TEST(CasprImport, EveryShippedFileValidates) {
  const fs::path dir = fs::path(CDPR_SOURCE_DIR) / "studies/robots/caspr";
  const fs::path tmp = test::process_temp_path("caspr_shipped");
  fs::create_directories(tmp);
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    ++n;
    const auto r = run_cdpr("robot '" + e.path().string() + "'", tmp);
    EXPECT_EQ(r.code, 0) << e.path() << "\n" << r.err;
    EXPECT_NE(r.out.find(": valid"), std::string::npos) << e.path();
    // Every file says where it comes from and what was assumed.
    const RobotModel robot = load_robot(e.path().string());
    EXPECT_NE(robot.params().source.find("darwinlau/CASPR commit "), std::string::npos) << e.path();
    EXPECT_FALSE(robot.params().notes.empty()) << e.path();
    // A suspended layout (every frame anchor above every platform anchor at home) has no
    // wrench closure, any other of CASPR's spatial robots surrounds its platform.
    const bool suspended =
        robot.frame_anchors().row(2).minCoeff() > robot.platform_anchors().row(2).maxCoeff();
    EXPECT_NE(r.out.find(suspended ? "wrench closure at home: no" : "wrench closure at home: yes"),
              std::string::npos)
        << e.path() << "\n"
        << r.out;
  }
  EXPECT_GE(n, 1);
  fs::remove_all(tmp);
}

TEST(CasprImport, MacarmCableLengthsMatchTheXml) {
  const fs::path tmp = test::process_temp_path("caspr_macarm");
  fs::create_directories(tmp);
  const auto r = run_cdpr(
      "robot import --from caspr '" + (kData / "MACARM").string() + "' --out macarm.json", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const RobotModel robot = load_robot((tmp / "macarm.json").string());
  ASSERT_EQ(robot.num_cables(), 8);
  EXPECT_EQ(robot.name(), "MACARM");

  // Typed from MACARM_bodies.xml and MACARM_cables.xml: mass 1, COM at the origin, inertia
  // diag(1, 1, 1) about the COM, q_initial (1.17, 1.17, 1.17, 0, 0, 0), parent location 0;
  // cables (attachment_reference "com", so the platform points are relative to the COM, here the
  // link origin) from base point a_i to platform point b_i, force 0 to 310 N.
  const std::vector<Vec3> a = {{0, 0, 0},    {0, 0, 2.34},    {0, 2.34, 0},    {0, 2.34, 2.34},
                               {2.34, 0, 0}, {2.34, 0, 2.34}, {2.34, 2.34, 0}, {2.34, 2.34, 2.34}};
  const std::vector<Vec3> b = {{-0.255, -0.165, -0.025}, {-0.255, -0.165, 0.025},
                               {-0.255, 0.165, -0.025},  {-0.255, 0.165, 0.025},
                               {0.255, -0.165, -0.025},  {0.255, -0.165, 0.025},
                               {0.255, 0.165, -0.025},   {0.255, 0.165, 0.025}};
  const Vec3 home(1.17, 1.17, 1.17);
  EXPECT_DOUBLE_EQ(robot.mass_kg(), 1.0);
  EXPECT_TRUE(robot.params().inertia_kg_m2.isApprox(Mat3::Identity()));
  EXPECT_TRUE(robot.params().com_platform_m.isZero());
  // The notes say what was assumed, and survive a round trip through the format.
  ASSERT_FALSE(robot.params().notes.empty());
  EXPECT_NE(robot.params().notes[0].find("(1.17, 1.17, 1.17)"), std::string::npos);
  EXPECT_EQ(robot_to_json(robot).at("notes").get<std::vector<std::string>>(), robot.params().notes);
  for (int i = 0; i < 8; ++i) {
    EXPECT_DOUBLE_EQ(robot.tension_bounds().lo[i], 0.0);
    EXPECT_DOUBLE_EQ(robot.tension_bounds().hi[i], 310.0);
  }

  // A CASPR pose q = (x, y, z, Euler XYZ angles): the platform at x, y, z with R = Rx Ry Rz.
  const Vec3 q_pos(1.3, 0.9, 1.25);
  const Mat3 R = (Eigen::AngleAxisd(0.1, Vec3::UnitX()) * Eigen::AngleAxisd(-0.2, Vec3::UnitY()) *
                  Eigen::AngleAxisd(0.3, Vec3::UnitZ()))
                     .toRotationMatrix();
  Pose pose;
  pose.p_world = q_pos - home;  // the file's home pose is CASPR's q_initial
  pose.R_world_platform = R;
  KinematicsData kd(robot);
  inverse_kinematics(robot, pose, kd);
  for (int i = 0; i < 8; ++i) {
    const double l = (a[i] - (q_pos + R * b[i])).norm();
    EXPECT_NEAR(kd.L[i], l, 1e-12) << "cable " << i;
  }
  // And at the home pose itself.
  inverse_kinematics(robot, Pose{}, kd);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(kd.L[i], (a[i] - (home + b[i])).norm(), 1e-12);
  fs::remove_all(tmp);
}

// CASPR's length of a cable over a <base_rotating_pulley>
// (BaseRotatingPulleyAttachment.ComputePulleyLeavingLocation, written out again here): the
// pulley centre one radius from the fixed point F, across the entry direction towards B, the
// tangent point A seen from B, the arc R acos(n1 . n2) from F to A, then the straight run to B.
double caspr_pulley_length(const Vec3& F, const Vec3& v_F, double R, const Vec3& B) {
  const Vec3 n = v_F.cross(B - F);
  const Vec3 v_FC = n.cross(v_F);
  const Vec3 C = F + R * v_FC.normalized();
  const double rho = R / (B - C).norm();
  const Vec3 A =
      C + rho * rho * (B - C) - rho * std::sqrt(1 - rho * rho) * n.normalized().cross(B - C);
  const double arc = R * std::acos((F - C).normalized().dot((A - C).normalized()));
  return arc + (B - A).norm();
}

TEST(CasprImport, CarocaPulleysGiveCasprsLengths) {
  const RobotModel robot =
      load_robot(CDPR_SOURCE_DIR "/studies/robots/caspr/CAROCA-with_rotating_pulleys.json");
  ASSERT_EQ(robot.num_cables(), 8);
  // Typed from CAROCA_cables.xml, cable set "with_rotating_pulleys", cables 1 and 2:
  // fixed_location, pulley_radius 0.045, cable_entry_vector (0, 0, 1), platform attachment
  // (attachment_reference "joint"); CAROCA_bodies.xml: q_initial (0, 0, 1, 0, 0, 0).
  const Vec3 F[2] = {{1.659, -2.850, 3.221}, {1.350, -3.159, 3.221}};
  const Vec3 b[2] = {{0.16, 0.14, 0.105}, {-0.13, -0.21, -0.105}};
  const Vec3 home(0, 0, 1), q_pos(0.3, -0.2, 1.4);
  const Mat3 R = (Eigen::AngleAxisd(0.05, Vec3::UnitX()) * Eigen::AngleAxisd(0.1, Vec3::UnitY()) *
                  Eigen::AngleAxisd(-0.15, Vec3::UnitZ()))
                     .toRotationMatrix();
  Pose pose;
  pose.p_world = q_pos - home;
  pose.R_world_platform = R;
  KinematicsData kd(robot);
  inverse_kinematics(robot, pose, kd);
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(kd.L[i], caspr_pulley_length(F[i], Vec3::UnitZ(), 0.045, q_pos + R * b[i]), 1e-9)
        << "cable " << i;
}

// The three robots converted by hand from the same CASPR models (studies/robots/SOURCES.md)
// agree with the imports in everything but the cable mass and diameter they assume.
TEST(CasprImport, ImportsMatchTheHandConvertedRobots) {
  const std::string dir = CDPR_SOURCE_DIR "/studies/robots/";
  for (const auto& [hand, imported] : std::vector<std::pair<std::string, std::string>>{
           {"cogiro.json", "caspr/CoGiRo.json"},
           {"acrobot.json", "caspr/ACROBOT.json"},
           {"ipanema1.json", "caspr/IPAnema_1.json"}}) {
    const RobotModel h = load_robot(dir + hand), c = load_robot(dir + imported);
    EXPECT_EQ(h.frame_anchors(), c.frame_anchors()) << imported;
    EXPECT_EQ(h.platform_anchors(), c.platform_anchors()) << imported;
    EXPECT_EQ(h.mass_kg(), c.mass_kg()) << imported;
    EXPECT_EQ(h.params().inertia_kg_m2, c.params().inertia_kg_m2) << imported;
    EXPECT_EQ(h.params().com_platform_m, c.params().com_platform_m) << imported;
    EXPECT_EQ(h.tension_bounds().lo, c.tension_bounds().lo) << imported;
    EXPECT_EQ(h.tension_bounds().hi, c.tension_bounds().hi) << imported;
    EXPECT_EQ(h.params().frame_half_extent_m, c.params().frame_half_extent_m) << imported;
    EXPECT_EQ(h.params().platform_half_size_m, c.params().platform_half_size_m) << imported;
  }
}

TEST(CasprImport, ComReferencedAttachmentsAddTheCom) {
  // MACARM with its centre of mass moved: its "com"-referenced platform points move with it.
  const fs::path tmp = test::process_temp_path("caspr_com");
  fs::create_directories(tmp / "model");
  std::string bodies = test::read_file(kData / "MACARM/MACARM_bodies.xml");
  const std::string from = "<com_location>0 0 0</com_location>";
  ASSERT_NE(bodies.find(from), std::string::npos);
  bodies.replace(bodies.find(from), from.size(), "<com_location>0.01 0.02 -0.03</com_location>");
  std::ofstream(tmp / "model/M_bodies.xml") << bodies;
  fs::copy_file(kData / "MACARM/MACARM_cables.xml", tmp / "model/M_cables.xml");
  const auto r = run_cdpr("robot import --from caspr model --out m.json", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const RobotModel robot = load_robot((tmp / "m.json").string());
  const Vec3 c(0.01, 0.02, -0.03);
  EXPECT_TRUE(robot.params().com_platform_m.isApprox(c));
  EXPECT_TRUE(robot.platform_anchors().col(0).isApprox(Vec3(-0.255, -0.165, -0.025) + c));
  EXPECT_TRUE(robot.frame_anchors().col(1).isApprox(Vec3(0, 0, 2.34) - Vec3(1.17, 1.17, 1.17)));
  fs::remove_all(tmp);
}

TEST(CasprImport, TwoLinksAreRefusedWithTheReason) {
  const fs::path tmp = test::process_temp_path("caspr_2s");
  fs::create_directories(tmp);
  const auto r = run_cdpr(
      "robot import --from caspr '" + (kData / "Example_2S").string() + "' --out two.json", tmp);
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("refused"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2 links"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("one rigid platform"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "two.json"));
  fs::remove_all(tmp);
}

}  // namespace
}  // namespace cdpr
