#include "path_follower_ros.h"

#include <geometry_msgs/Twist.h>
#include <tf2/exceptions.h>

#include <cmath>
#include <limits>

#include "ros_params.h"

namespace lifelong_nav
{
namespace
{
double yawOf(const geometry_msgs::Quaternion& q)
{
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

sim::Pose2D poseOf(const geometry_msgs::TransformStamped& t)
{
  return {t.transform.translation.x, t.transform.translation.y, yawOf(t.transform.rotation)};
}
}  // namespace

PathFollowerRos::PathFollowerRos(const ros::NodeHandle& nh, const ros::NodeHandle& pnh)
  : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_)
{}

bool PathFollowerRos::init()
{
  sim::FollowerParams p;
  const char* node = "path_follower";
  // Strictly typed (ros_params.h): a value of the wrong type is an error naming it, never the default.
  const bool ok =
      readParam(pnh_, "global_frame", global_frame_, node) && readParam(pnh_, "base_frame", base_frame_, node) &&
      readNumber(pnh_, "control_rate", control_rate_, node, 0.0, false, 1000.0) &&
      readNumber(pnh_, "transform_tolerance", transform_tolerance_, node, 0.0, true, 3600.0) &&
      readParam(pnh_, "max_linear_speed", p.max_linear_speed, node) &&
      readParam(pnh_, "max_angular_speed", p.max_angular_speed, node) &&
      readParam(pnh_, "max_linear_acceleration", p.max_linear_acceleration, node) &&
      readParam(pnh_, "max_angular_acceleration", p.max_angular_acceleration, node) &&
      readParam(pnh_, "waypoint_tolerance", p.waypoint_tolerance, node) &&
      readParam(pnh_, "goal_tolerance", p.goal_tolerance, node) && readParam(pnh_, "heading_gain", p.heading_gain, node) &&
      readParam(pnh_, "linear_gain", p.linear_gain, node) &&
      readParam(pnh_, "rotate_in_place_angle", p.rotate_in_place_angle, node) &&
      readParam(pnh_, "corner_angle", p.corner_angle, node) &&
      readParam(pnh_, "blocked_timeout", p.blocked_timeout, node) &&
      readParam(pnh_, "progress_epsilon", p.progress_epsilon, node) &&
      readParam(pnh_, "max_control_gap", p.max_control_gap, node) &&
      readNumber(pnh_, "obstacle_stop_distance", obstacle_stop_distance_, node, 0.0, true, 10.0) &&
      readNumber(pnh_, "obstacle_cone", obstacle_cone_, node, 0.0, true, M_PI) &&
      readParam(pnh_, "command_when_idle", command_when_idle_, node);
  if (!ok)
    return false;
  obstacle_range_ = obstacle_ahead_ = std::numeric_limits<double>::infinity();
  // TurtleBot3 Burger limits: the follower never asks for more than the base can do.
  if (p.max_linear_speed > 0.22 || p.max_angular_speed > 2.84)
  {
    ROS_WARN("path_follower_node: speed limits above the TurtleBot3's (0.22 m/s, 2.84 rad/s) are capped to them");
    p.max_linear_speed = std::min(p.max_linear_speed, 0.22);
    p.max_angular_speed = std::min(p.max_angular_speed, 2.84);
  }
  try
  {
    controller_ = std::make_unique<sim::FollowerController>(p);
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("path_follower_node: %s", e.what());
    return false;
  }
  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 10);
  status_pub_ = pnh_.advertise<FollowerStatus>("status", 10, true);
  path_sub_ = pnh_.subscribe("path", 1, &PathFollowerRos::onPath, this);
  if (obstacle_stop_distance_ > 0.0)
    scan_sub_ = nh_.subscribe("scan", 1, &PathFollowerRos::onScan, this);
  timer_ = nh_.createTimer(ros::Duration(1.0 / control_rate_), &PathFollowerRos::onTimer, this);
  publishStatus();
  ROS_INFO("path_follower_node: following %s in %s (base %s) at %g Hz", path_sub_.getTopic().c_str(),
           global_frame_.c_str(), base_frame_.c_str(), control_rate_);
  return true;
}

void PathFollowerRos::onPath(const nav_msgs::Path::ConstPtr& msg)
{
  try
  {
    std::vector<sim::Pose2D> points;
    points.reserve(msg->poses.size());
    for (const auto& ps : msg->poses)
      points.push_back({ps.pose.position.x, ps.pose.position.y, yawOf(ps.pose.orientation)});
    path_frame_ = msg->header.frame_id.empty() ? global_frame_ : msg->header.frame_id;
    path_stamp_ = msg->header.stamp;
    const double now = ros::Time::now().toSec();
    if (!controller_->setPath(points, now))
      ROS_WARN("path_follower_node: %s", controller_->message().c_str());
    else if (points.empty())
      ROS_INFO("path_follower_node: empty path: stopping");
    else
      ROS_INFO("path_follower_node: new path of %zu poses in %s (replaces any previous one)", points.size(),
               path_frame_.c_str());
    if (controller_->state() != sim::FollowerState::Following)
      publishStop();
    else
      stopped_ = false;
    publishStatus();
    // A new path is driven at once, not at the next tick of the control timer (up to a control period later).
    if (controller_->state() == sim::FollowerState::Following)
      onTimer(ros::TimerEvent());
  }
  catch (const std::exception& e)
  {
    ROS_ERROR("path_follower_node: path ignored: %s", e.what());
  }
}

void PathFollowerRos::onScan(const sensor_msgs::LaserScan::ConstPtr& msg)
{
  obstacle_range_ = sim::nearestAhead(msg->ranges, msg->angle_min, msg->angle_increment, obstacle_cone_);
  obstacle_stamp_ = msg->header.stamp;
}

double PathFollowerRos::obstacleAhead(const sim::Pose2D& robot)
{
  if (!std::isfinite(obstacle_range_))
    return obstacle_range_;
  // Where the robot was when the scan was taken; a scan newer than the robot's newest transform has nothing to be
  // carried forward by.
  sim::Pose2D at_scan = robot;
  try
  {
    at_scan = poseOf(tf_buffer_.lookupTransform(path_frame_, base_frame_, obstacle_stamp_));
  }
  catch (const tf2::TransformException&)
  {
  }
  return sim::rangeFrom(obstacle_range_, at_scan, robot);
}

bool PathFollowerRos::lookupRobot(sim::Pose2D& pose)
{
  try
  {
    const geometry_msgs::TransformStamped t = tf_buffer_.lookupTransform(path_frame_, base_frame_, ros::Time(0));
    const double age = (ros::Time::now() - t.header.stamp).toSec();
    if (transform_tolerance_ > 0.0 && !t.header.stamp.isZero() && age > transform_tolerance_)
    {
      tf_problem_ = "transform " + path_frame_ + " -> " + base_frame_ + " is " + std::to_string(age) + " s old";
      return false;
    }
    pose = poseOf(t);
    tf_problem_.clear();
    return true;
  }
  catch (const tf2::TransformException& e)
  {
    tf_problem_ = e.what();
    return false;
  }
}

void PathFollowerRos::onTimer(const ros::TimerEvent&)
{
  try
  {
    if (controller_->state() != sim::FollowerState::Following)
    {
      if (!stopped_ || command_when_idle_)
        publishStop();
      return;
    }
    sim::Pose2D robot;
    if (!lookupRobot(robot))
    {
      ROS_WARN_THROTTLE(2.0, "path_follower_node: holding still, no robot pose: %s", tf_problem_.c_str());
      // A zero command every cycle while a path is pending: the base keeps still, and a simulator in lockstep
      // waits for this controller (its tf then catches up) instead of running ahead without it. The time held
      // does not count towards the blocked timeout.
      controller_->hold(ros::Time::now().toSec());
      publishStop();
      publishStatus();
      return;
    }
    sim::BodyVelocity v = controller_->update(robot, ros::Time::now().toSec());
    obstacle_ahead_ = obstacleAhead(robot);
    const bool obstacle = obstacle_stop_distance_ > 0.0 && obstacle_ahead_ < obstacle_stop_distance_;
    if (obstacle && v.linear > 0.0)
    {
      // Hold still rather than touch: without progress the control law reports BLOCKED after its timeout.
      v.linear = 0.0;
      ROS_WARN_THROTTLE(2.0, "path_follower_node: obstacle %.2f m ahead: holding", obstacle_ahead_);
    }
    if (controller_->state() == sim::FollowerState::Following)
    {
      geometry_msgs::Twist cmd;
      cmd.linear.x = v.linear;
      cmd.angular.z = v.angular;
      cmd_pub_.publish(cmd);
      stopped_ = false;
    }
    else
    {
      publishStop();
      if (controller_->state() == sim::FollowerState::Blocked)
        ROS_WARN("path_follower_node: %s", controller_->message().c_str());
      else
        ROS_INFO("path_follower_node: %s", controller_->message().c_str());
    }
    publishStatus();
  }
  catch (const std::exception& e)
  {
    ROS_ERROR_THROTTLE(1.0, "path_follower_node: control step failed: %s", e.what());
    publishStop();
  }
}

void PathFollowerRos::publishStop()
{
  cmd_pub_.publish(geometry_msgs::Twist());
  stopped_ = true;
}

void PathFollowerRos::publishStatus()
{
  FollowerStatus s;
  s.header.stamp = ros::Time::now();
  s.header.frame_id = path_frame_.empty() ? global_frame_ : path_frame_;
  s.path_stamp = path_stamp_;
  s.state = static_cast<uint8_t>(controller_->state());
  s.target_index = static_cast<uint32_t>(controller_->targetIndex());
  s.num_poses = static_cast<uint32_t>(controller_->numPoints());
  s.distance_remaining = controller_->distanceRemaining();
  s.message = tf_problem_.empty() ? controller_->message() : "waiting for tf: " + tf_problem_;
  if (controller_->state() == sim::FollowerState::Blocked && obstacle_ahead_ < obstacle_stop_distance_)
    s.message += " (obstacle " + std::to_string(obstacle_ahead_).substr(0, 4) + " m ahead)";
  status_pub_.publish(s);
  last_state_ = controller_->state();
}
}  // namespace lifelong_nav
