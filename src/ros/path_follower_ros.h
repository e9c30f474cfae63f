/// @file path_follower_ros.h
/// ROS wrapper of sim::FollowerController: follows a nav_msgs/Path received on ~path (poses in any
/// frame tf2 can relate to ~base_frame, normally map) by publishing cmd_vel, and reports progress,
/// arrival and blockage as lifelong_nav/FollowerStatus on ~status (latched). A new path replaces the
/// old one; an empty path stops the robot. It fails safe (docs/ros_api.md, path_follower_node): the robot stops when
/// the path's publisher is gone, when the lidar is silent for ~scan_timeout, and when tf is stale; the reason is in
/// ~status and on /diagnostics.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <lifelong_nav/FollowerStatus.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <map>
#include <memory>
#include <set>
#include <string>

#include "lifelong_nav/sim/follower_controller.h"

namespace lifelong_nav
{
class PathFollowerRos
{
public:
  PathFollowerRos(const ros::NodeHandle& nh, const ros::NodeHandle& pnh);

  /// Read the parameters once, connect topics and start the control timer. Logs a ROS_FATAL and returns false on a
  /// parameter it cannot use or a combination of limits it cannot hold (sim::SafetyLimits::validate).
  bool init();

private:
  void onPath(const ros::MessageEvent<nav_msgs::Path const>& event);
  void onScan(const sensor_msgs::LaserScan::ConstPtr& msg);
  void onTimer(const ros::TimerEvent& event);
  void onStatusSubscriber(const ros::SingleSubscriberPublisher& sub);
  void onStatusUnsubscriber(const ros::SingleSubscriberPublisher& sub);
  /// The path being driven is dropped and the robot stopped (a fail-safe stop), `why` in ~status and the log.
  void failSafeStop(const std::string& why);
  /// The robot in the path's frame now: tf's latest pose, moved on by the command held since its stamp.
  bool lookupRobot(sim::Pose2D& pose);
  /// What the safety stop allows this step, with the reason in hold_reason_ when it restricts.
  sim::MotionLimit safetyLimit();
  void publishStatus();
  void publishStop();
  void diagScan(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void diagTf(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void diagFollower(diagnostic_updater::DiagnosticStatusWrapper& stat);

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  std::unique_ptr<sim::FollowerController> controller_;
  std::unique_ptr<sim::ScanGuard> scan_guard_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  sim::SafetyLimits limits_;

  std::string global_frame_ = "map";
  std::string base_frame_ = "base_footprint";
  std::string odom_frame_ = "odom";  ///< where scans are kept and carried forward; empty: the path's frame
  std::string path_frame_;
  ros::Time path_stamp_;  ///< header.stamp of the path being followed, echoed in ~status
  double transform_tolerance_ = 0.5;

  // Liveness of the path's publisher ("owner"). Its subscription to ~status drops the moment its process dies (the
  // kernel closes the socket, even on SIGKILL); a path whose owner does not subscribe is guarded only by
  // ~path_timeout.
  std::string path_owner_;                      ///< caller id of the node that published the path driven
  std::map<std::string, int> status_subscribers_;  ///< caller id -> connections to ~status
  std::set<std::string> warned_untracked_;
  double path_timeout_ = 0.0;  ///< s without a message on ~path before a path is dropped; 0 = off
  ros::Time last_path_msg_;

  ros::Subscriber path_sub_, scan_sub_;
  ros::Publisher cmd_pub_, status_pub_;
  ros::Timer timer_;
  std::string tf_problem_;
  std::string hold_reason_;  ///< why the robot is held still this step (empty: it drives)
  std::string stop_reason_;  ///< why the last path was dropped by a fail-safe stop (empty: none)
  std::string scan_problem_;  ///< why the last scan received could not be used (empty: it was)
  bool stopped_ = true;
  sim::BodyVelocity last_command_;  ///< what cmd_vel last said (a stale pose is moved on by it)
  /// A zero command every cycle while idle too: with a simulator in lockstep (real_time_factor 0) the clock then
  /// always waits for this controller, and never runs ahead of a path that is about to arrive.
  bool command_when_idle_ = false;
  double obstacle_ahead_ = 0.0;  ///< m, nearest return ahead at the last control step (inf: none, NaN: no fresh scan)
};
}  // namespace lifelong_nav
