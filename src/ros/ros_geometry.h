/// @file ros_geometry.h
/// The one yaw <-> quaternion conversion of the ROS side, tf2's: the robot, its poses and the maps are planar, so a
/// rotation is carried as a yaw about z (docs/ros_api.md, frames).
#pragma once

#include <geometry_msgs/Quaternion.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>

namespace lifelong_nav
{
/// The yaw of a rotation (rad, counter-clockwise about z); 0 for the all-zero quaternion.
inline double yawOf(const tf2::Quaternion& q)
{
  return tf2::getYaw(q);
}

inline double yawOf(const geometry_msgs::Quaternion& q)
{
  return tf2::getYaw(tf2::Quaternion(q.x, q.y, q.z, q.w));
}

/// The rotation by `yaw` about z.
inline geometry_msgs::Quaternion quaternionOfYaw(double yaw)
{
  tf2::Quaternion t;
  t.setRPY(0.0, 0.0, yaw);
  geometry_msgs::Quaternion q;
  q.x = t.x();
  q.y = t.y();
  q.z = t.z();
  q.w = t.w();
  return q;
}
}  // namespace lifelong_nav
