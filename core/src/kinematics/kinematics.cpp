#include "cdpr/kinematics/kinematics.hpp"

namespace cdpr {

KinematicsData::KinematicsData(const RobotModel& robot) {
  const int m = robot.num_cables();
  E.setZero(3, m);
  l.setZero(3, m);
  L.setZero(m);
  s.setZero(3, m);
  J.setZero(m, 6);
}

void inverse_kinematics(const RobotModel& robot, const Pose& pose, KinematicsData& d) {
  const int m = robot.num_cables();
  const Mat3M& a = robot.frame_anchors();
  const Mat3M& b = robot.platform_anchors();
  d.E.noalias() = pose.R_world_platform * b;
  for (int i = 0; i < m; ++i) {
    const Vec3 li = pose.p_world + d.E.col(i) - a.col(i);  // paper eq. 1
    const double Li = li.norm();                           // paper eq. 2
    const Vec3 si = li / Li;
    d.l.col(i) = li;
    d.L[i] = Li;
    d.s.col(i) = si;
    d.J.row(i).head<3>() = si.transpose();  // paper eq. 5
    d.J.row(i).tail<3>() = d.E.col(i).cross(si).transpose();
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
