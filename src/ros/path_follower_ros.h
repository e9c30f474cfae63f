/// @file path_follower_ros.h
/// ROS wrapper of sim::FollowerController: follows a nav_msgs/Path received on ~path (poses in any
/// frame tf2 can relate to ~base_frame, normally map) by publishing cmd_vel, and reports progress,
/// arrival and blockage as lifelong_nav/FollowerStatus on ~status (latched). A new path replaces the
/// old one; an empty path stops the robot.
#pragma once

#include <lifelong_nav/FollowerStatus.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/LaserScan.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <memory>
#include <string>

#include "lifelong_nav/sim/follower_controller.h"

namespace lifelong_nav
{
class PathFollowerRos
{
public:
  PathFollowerRos(const ros::NodeHandle& nh, const ros::NodeHandle& pnh);

  /// Read the parameters once, connect topics and start the control timer. Logs and returns false on error.
  bool init();

private:
  void onPath(const nav_msgs::Path::ConstPtr& msg);
  void onScan(const sensor_msgs::LaserScan::ConstPtr& msg);
  void onTimer(const ros::TimerEvent& event);
  bool lookupRobot(sim::Pose2D& pose);
  /// The last scan's nearest return in the cone, carried forward to the robot at `robot` (sim::rangeFrom).
  double obstacleAhead(const sim::Pose2D& robot);
  void publishStatus();
  void publishStop();

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  std::unique_ptr<sim::FollowerController> controller_;

  std::string global_frame_ = "map";
  std::string base_frame_ = "base_footprint";
  std::string path_frame_;
  ros::Time path_stamp_;  ///< header.stamp of the path being followed, echoed in ~status
  double control_rate_ = 20.0;
  double transform_tolerance_ = 0.5;

  ros::Subscriber path_sub_, scan_sub_;
  ros::Publisher cmd_pub_, status_pub_;
  ros::Timer timer_;
  sim::FollowerState last_state_ = sim::FollowerState::Idle;
  std::string tf_problem_;
  bool stopped_ = true;
  // Safety stop: no forward motion while the scan sees something closer than obstacle_stop_distance_ within
  // obstacle_cone_ of straight ahead (the control law itself knows only the path).
  /// A zero command every cycle while idle too: with a simulator in lockstep (real_time_factor 0) the clock then
  /// always waits for this controller, and never runs ahead of a path that is about to arrive.
  bool command_when_idle_ = false;
  double obstacle_stop_distance_ = 0.27;  ///< m from the scanner, 0 = off
  double obstacle_cone_ = 0.6;            ///< rad, half-angle around the robot's heading
  double obstacle_range_ = 0.0;           ///< m, nearest return in the cone of the last scan (inf: none)
  ros::Time obstacle_stamp_;              ///< that scan's stamp
  double obstacle_ahead_ = 0.0;           ///< m, that return as seen from the robot at the last control step
};
}  // namespace lifelong_nav
