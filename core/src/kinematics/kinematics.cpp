#include "cdpr/kinematics/kinematics.hpp"

#include "cdpr/kinematics/cable_length.hpp"
#include "cdpr/kinematics/pulley.hpp"

namespace cdpr {

KinematicsData::KinematicsData(const RobotModel& robot) {
  const int m = robot.num_cables();
  E.setZero(3, m);
  l.setZero(3, m);
  L.setZero(m);
  s.setZero(3, m);
  J.setZero(m, 6);
  exit = robot.frame_anchors();
}

void inverse_kinematics(const RobotModel& robot, const Pose& pose, KinematicsData& d) {
  if (robot.has_pulleys()) return inverse_kinematics_with_pulleys(robot, pose, d);
  const int m = robot.num_cables();
  const Mat3M& a = robot.frame_anchors();
  const Mat3M& b = robot.platform_anchors();
  for (int i = 0; i < m; ++i) {
    const CableGeometry<double> c =
        cable_geometry<double>(pose.p_world, pose.R_world_platform, a.col(i), b.col(i));
    const Vec3 si = c.l * (1.0 / c.L);  // one division, not three
    d.E.col(i) = c.E;
    d.l.col(i) = c.l;
    d.L[i] = c.L;
    d.s.col(i) = si;
    d.J.row(i).head<3>() = si.transpose();  // paper eq. 5
    d.J.row(i).tail<3>() = c.E.cross(si).transpose();
  }
}

VecM cable_lengths(const RobotModel& robot, const Pose& pose) {
  KinematicsData d(robot);
  inverse_kinematics(robot, pose, d);
  return d.L;
}

Mat3M anchor_velocities(const KinematicsData& d, const Vec6& twist) {
  const Vec3 v = twist.head<3>(), w = twist.tail<3>();
  Mat3M out(3, d.E.cols());
  for (int i = 0; i < d.E.cols(); ++i) out.col(i) = v + w.cross(d.E.col(i));
  return out;
}

}  // namespace cdpr
