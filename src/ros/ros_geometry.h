/// @file ros_geometry.h
/// Between ROS messages and the core's planar geometry, in one place for every node: the one yaw <-> quaternion
/// conversion of the ROS side, tf2's (the robot, its poses and the maps are planar, so a rotation is carried as a
/// yaw about z), a transform as a planar pose, and a LaserScan as the core's readings.
#pragma once

#include <geometry_msgs/Quaternion.h>
#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>

#include "lifelong_nav/sim/follower_controller.h"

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

/// A transform as the planar pose of its child in its parent frame.
inline sim::Pose2D poseOf(const geometry_msgs::TransformStamped& t)
{
  return { t.transform.translation.x, t.transform.translation.y, yawOf(t.transform.rotation) };
}

/// A scan's ranges and angles as the core reads them (sim::scanPoints).
inline sim::LaserScanReadings readingsOf(const sensor_msgs::LaserScan& scan)
{
  sim::LaserScanReadings r;
  r.ranges = scan.ranges;
  r.angle_min = scan.angle_min;
  r.angle_increment = scan.angle_increment;
  r.range_min = scan.range_min;
  r.range_max = scan.range_max;
  return r;
}
}  // namespace lifelong_nav
