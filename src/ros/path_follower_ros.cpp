#include "path_follower_ros.h"

#include <diagnostic_msgs/DiagnosticStatus.h>
#include <geometry_msgs/Twist.h>
#include <tf2/exceptions.h>

#include <cmath>
#include <limits>

#include "lifelong_nav/text.h"
#include "ros_geometry.h"
#include "ros_params.h"

namespace lifelong_nav
{
namespace
{
constexpr const char* kNode = "path_follower";

const char* stateName(sim::FollowerState s)
{
  switch (s)
  {
    case sim::FollowerState::Idle:
      return "IDLE";
    case sim::FollowerState::Following:
      return "FOLLOWING";
    case sim::FollowerState::Arrived:
      return "ARRIVED";
    case sim::FollowerState::Blocked:
      return "BLOCKED";
  }
  return "?";
}
}  // namespace

PathFollowerRos::PathFollowerRos(const ros::NodeHandle& nh, const ros::NodeHandle& pnh)
  : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_)
{}

bool PathFollowerRos::init()
{
  sim::FollowerParams p;
  // Strictly typed (ros_params.h): a value of the wrong type is an error naming it, never the default.
  const bool ok =
      readParam(pnh_, "global_frame", global_frame_, kNode) && readParam(pnh_, "base_frame", base_frame_, kNode) &&
      readParam(pnh_, "odom_frame", odom_frame_, kNode) &&
      readNumber(pnh_, "control_rate", limits_.control_rate, kNode, 0.0, false, 1000.0) &&
      readNumber(pnh_, "transform_tolerance", transform_tolerance_, kNode, 0.0, true, 3600.0) &&
      readParam(pnh_, "max_linear_speed", p.max_linear_speed, kNode) &&
      readParam(pnh_, "max_angular_speed", p.max_angular_speed, kNode) &&
      readParam(pnh_, "max_linear_acceleration", p.max_linear_acceleration, kNode) &&
      readParam(pnh_, "max_angular_acceleration", p.max_angular_acceleration, kNode) &&
      readParam(pnh_, "waypoint_tolerance", p.waypoint_tolerance, kNode) &&
      readParam(pnh_, "goal_tolerance", p.goal_tolerance, kNode) &&
      readParam(pnh_, "yaw_tolerance", p.yaw_tolerance, kNode) &&
      readParam(pnh_, "heading_gain", p.heading_gain, kNode) && readParam(pnh_, "linear_gain", p.linear_gain, kNode) &&
      readParam(pnh_, "rotate_in_place_angle", p.rotate_in_place_angle, kNode) &&
      readParam(pnh_, "corner_angle", p.corner_angle, kNode) &&
      readParam(pnh_, "blocked_timeout", p.blocked_timeout, kNode) &&
      readParam(pnh_, "progress_epsilon", p.progress_epsilon, kNode) &&
      readParam(pnh_, "max_control_gap", p.max_control_gap, kNode) &&
      readParam(pnh_, "footprint_radius", limits_.footprint_radius, kNode) &&
      readParam(pnh_, "obstacle_stop_distance", limits_.obstacle_stop_distance, kNode) &&
      readParam(pnh_, "obstacle_cone", limits_.obstacle_cone, kNode) &&
      readParam(pnh_, "scan_timeout", limits_.scan_timeout, kNode) &&
      readNumber(pnh_, "path_timeout", path_timeout_, kNode, 0.0, true, 3600.0) &&
      readParam(pnh_, "command_when_idle", command_when_idle_, kNode);
  if (!ok)
    return false;
  try
  {
    // Every limit is checked, alone and together: a value the follower cannot hold is refused, never capped.
    limits_.validate(p);
    controller_ = std::make_unique<sim::FollowerController>(p);
    if (limits_.obstacle_stop_distance > 0.0)
      scan_guard_ =
          std::make_unique<sim::ScanGuard>(limits_.scan_timeout, limits_.obstacle_cone, ros::Time::now().toSec());
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("%s: %s (config/path_follower.yaml, docs/real_robot.md)", kNode, e.what());
    return false;
  }
  obstacle_ahead_ = std::numeric_limits<double>::infinity();
  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 10);
  status_pub_ = pnh_.advertise<FollowerStatus>(
      "status", 10, [this](const ros::SingleSubscriberPublisher& s) { onStatusSubscriber(s); },
      [this](const ros::SingleSubscriberPublisher& s) { onStatusUnsubscriber(s); }, ros::VoidConstPtr(), true);
  path_sub_ = pnh_.subscribe("path", 1, &PathFollowerRos::onPath, this);
  if (scan_guard_)
    scan_sub_ = nh_.subscribe("scan", 1, &PathFollowerRos::onScan, this);
  else
    ROS_WARN("%s: ~obstacle_stop_distance is 0: no safety stop, the lidar is not read", kNode);
  diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh_, pnh_);
  diagnostics_->setHardwareID(base_frame_);
  diagnostics_->add("scan", this, &PathFollowerRos::diagScan);
  diagnostics_->add("tf", this, &PathFollowerRos::diagTf);
  diagnostics_->add("follower", this, &PathFollowerRos::diagFollower);
  timer_ = nh_.createTimer(ros::Duration(1.0 / limits_.control_rate), &PathFollowerRos::onTimer, this);
  publishStatus();
  ROS_INFO("%s: following %s in %s (base %s, scans kept in %s) at %g Hz; %.2f m/s, stop %.2f m ahead, scan timeout "
           "%.2f s, path timeout %s",
           kNode, path_sub_.getTopic().c_str(), global_frame_.c_str(), base_frame_.c_str(),
           odom_frame_.empty() ? "the path's frame" : odom_frame_.c_str(), limits_.control_rate, p.max_linear_speed,
           limits_.obstacle_stop_distance, limits_.scan_timeout,
           path_timeout_ > 0.0 ? (fixedDecimal(path_timeout_, 2) + " s").c_str() : "off");
  return true;
}

// ---- the path and its owner ------------------------------------------------------------------------------------

void PathFollowerRos::onPath(const ros::MessageEvent<nav_msgs::Path const>& event)
{
  const nav_msgs::Path::ConstPtr msg = event.getConstMessage();
  try
  {
    last_path_msg_ = ros::Time::now();
    const std::string owner = event.getPublisherName();
    // The same path again (its stamp and size unchanged) is its publisher saying it is alive, not a new path.
    if (!msg->poses.empty() && msg->header.stamp == path_stamp_ && owner == path_owner_ &&
        msg->poses.size() == controller_->numPoints())
      return;
    std::vector<sim::Pose2D> points;
    points.reserve(msg->poses.size());
    for (const auto& ps : msg->poses)
      points.push_back({ps.pose.position.x, ps.pose.position.y, yawOf(ps.pose.orientation)});
    // A path whose last two poses share a position ends with a turn on the spot to the last one's orientation
    // (docs/ros_api.md; the planner's final yaw): unless that orientation is unset (all zero).
    bool final_heading = false;
    if (msg->poses.size() >= 2)
    {
      const geometry_msgs::Pose& a = msg->poses[msg->poses.size() - 2].pose;
      const geometry_msgs::Pose& b = msg->poses.back().pose;
      const geometry_msgs::Quaternion& q = b.orientation;
      final_heading = a.position.x == b.position.x && a.position.y == b.position.y &&
                      q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w > 1e-6;
    }
    path_frame_ = msg->header.frame_id.empty() ? global_frame_ : msg->header.frame_id;
    path_stamp_ = msg->header.stamp;
    path_owner_ = owner;
    stop_reason_.clear();
    const double now = ros::Time::now().toSec();
    if (!controller_->setPath(points, now, final_heading))
      ROS_WARN("%s: %s", kNode, controller_->message().c_str());
    else if (points.empty())
      ROS_INFO("%s: empty path from %s: stopping", kNode, owner.c_str());
    else
    {
      ROS_INFO("%s: new path of %zu poses in %s from %s (replaces any previous one)", kNode, points.size(),
               path_frame_.c_str(), owner.c_str());
      if (status_subscribers_.count(owner) == 0 && path_timeout_ <= 0.0 && warned_untracked_.insert(owner).second)
        ROS_WARN("%s: %s does not subscribe to %s and ~path_timeout is 0: should it die, nothing stops its path "
                 "(docs/ros_api.md)",
                 kNode, owner.c_str(), status_pub_.getTopic().c_str());
    }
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
    ROS_ERROR("%s: path ignored: %s", kNode, e.what());
  }
}

void PathFollowerRos::onStatusSubscriber(const ros::SingleSubscriberPublisher& sub)
{
  ++status_subscribers_[sub.getSubscriberName()];
}

void PathFollowerRos::onStatusUnsubscriber(const ros::SingleSubscriberPublisher& sub)
{
  const std::string name = sub.getSubscriberName();
  auto it = status_subscribers_.find(name);
  if (it != status_subscribers_.end() && --it->second <= 0)
    status_subscribers_.erase(it);
  if (name == path_owner_ && status_subscribers_.count(name) == 0)
  {
    if (controller_->state() == sim::FollowerState::Following)
      failSafeStop("the path's publisher " + name + " is gone (its subscription to " + status_pub_.getTopic() +
                   " dropped)");
    path_owner_.clear();
  }
}

void PathFollowerRos::failSafeStop(const std::string& why)
{
  stop_reason_ = why;
  controller_->clear("stopped: " + why);
  publishStop();
  ROS_WARN("%s: stopped: %s", kNode, why.c_str());
  publishStatus();
}

// ---- the lidar --------------------------------------------------------------------------------------------------

void PathFollowerRos::onScan(const sensor_msgs::LaserScan::ConstPtr& msg)
{
  const std::string frame = msg->header.frame_id.empty() ? base_frame_ : msg->header.frame_id;
  const std::string carry_frame = odom_frame_.empty() ? (path_frame_.empty() ? global_frame_ : path_frame_)
                                                      : odom_frame_;
  try
  {
    if (msg->header.stamp.isZero())
      throw std::runtime_error("the scan has no stamp");
    // Where the scanner is on the base (base_scan may be turned or offset; a static mount answers at any time) and
    // where the base was in the odom frame when the scan was taken.
    geometry_msgs::TransformStamped mount;
    try
    {
      mount = tf_buffer_.lookupTransform(base_frame_, frame, msg->header.stamp);
    }
    catch (const tf2::TransformException&)
    {
      mount = tf_buffer_.lookupTransform(base_frame_, frame, ros::Time(0));
    }
    geometry_msgs::TransformStamped base;
    try
    {
      base = tf_buffer_.lookupTransform(carry_frame, base_frame_, msg->header.stamp);
    }
    catch (const tf2::TransformException&)
    {
      // A scan newer than the newest odometry: the newest, if it is close enough in time.
      base = tf_buffer_.lookupTransform(carry_frame, base_frame_, ros::Time(0));
      const double gap = std::fabs((msg->header.stamp - base.header.stamp).toSec());
      if (!base.header.stamp.isZero() && gap > transform_tolerance_)
        throw std::runtime_error(carry_frame + " -> " + base_frame_ + " is " + fixedDecimal(gap, 2) +
                                 " s from the scan's stamp");
    }
    scan_guard_->setScan(sim::scanPoints(readingsOf(*msg), sim::compose(poseOf(base), poseOf(mount))),
                         msg->header.stamp.toSec());
    scan_problem_.clear();
  }
  catch (const std::exception& e)
  {
    scan_problem_ = e.what();
    ROS_WARN_THROTTLE(2.0, "%s: scan in %s not used: %s", kNode, frame.c_str(), e.what());
  }
}

sim::MotionLimit PathFollowerRos::safetyLimit()
{
  hold_reason_.clear();
  obstacle_ahead_ = std::numeric_limits<double>::infinity();
  if (!scan_guard_)
    return sim::MotionLimit::None;
  const double now = ros::Time::now().toSec();
  if (!scan_guard_->fresh(now))
  {
    obstacle_ahead_ = std::numeric_limits<double>::quiet_NaN();
    hold_reason_ = "no scan for " + fixedDecimal(scan_guard_->age(now), 2) + " s on " + scan_sub_.getTopic();
    if (!scan_problem_.empty())
      hold_reason_ += " (the last could not be used: " + scan_problem_ + ")";
    return sim::MotionLimit::Stop;
  }
  const std::string carry_frame = odom_frame_.empty() ? path_frame_ : odom_frame_;
  sim::Pose2D robot;
  try
  {
    robot = poseOf(tf_buffer_.lookupTransform(carry_frame, base_frame_, ros::Time(0)));
  }
  catch (const tf2::TransformException& e)
  {
    obstacle_ahead_ = std::numeric_limits<double>::quiet_NaN();
    hold_reason_ = std::string("the scan cannot be carried forward: ") + e.what();
    return sim::MotionLimit::Stop;
  }
  obstacle_ahead_ = scan_guard_->ahead(robot, now);
  if (obstacle_ahead_ < limits_.obstacle_stop_distance)
  {
    hold_reason_ = "obstacle " + fixedDecimal(obstacle_ahead_, 2) + " m ahead";
    return sim::MotionLimit::NoForward;
  }
  return sim::MotionLimit::None;
}

// ---- control ----------------------------------------------------------------------------------------------------

bool PathFollowerRos::lookupRobot(sim::Pose2D& pose)
{
  try
  {
    const geometry_msgs::TransformStamped t = tf_buffer_.lookupTransform(path_frame_, base_frame_, ros::Time(0));
    const double age = (ros::Time::now() - t.header.stamp).toSec();
    if (transform_tolerance_ > 0.0 && !t.header.stamp.isZero() && age > transform_tolerance_)
    {
      tf_problem_ = "transform " + path_frame_ + " -> " + base_frame_ + " is " + fixedDecimal(age, 2) + " s old";
      return false;
    }
    // tf's latest pose can be a few control steps old (a busy machine, lockstep): where the base is now, driving
    // the last command since, is what the controller steers from (docs/sim.md, "Path follower").
    pose = sim::advancePose(poseOf(t), last_command_, t.header.stamp.isZero() ? 0.0 : std::max(0.0, age));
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
    diagnostics_->update();
    if (controller_->state() != sim::FollowerState::Following)
    {
      hold_reason_.clear();
      if (!stopped_ || command_when_idle_)
        publishStop();
      return;
    }
    if (path_timeout_ > 0.0 && (ros::Time::now() - last_path_msg_).toSec() > path_timeout_)
    {
      failSafeStop("no message on " + path_sub_.getTopic() + " for " +
                   fixedDecimal((ros::Time::now() - last_path_msg_).toSec(), 2) + " s (~path_timeout " + fixedDecimal(path_timeout_, 2) +
                   " s)");
      return;
    }
    sim::Pose2D robot;
    if (!lookupRobot(robot))
    {
      ROS_WARN_THROTTLE(2.0, "%s: holding still, no robot pose: %s", kNode, tf_problem_.c_str());
      // A zero command every cycle while a path is pending: the base keeps still, and a simulator in lockstep
      // waits for this controller (its tf then catches up) instead of running ahead without it. The time held
      // does not count towards the blocked timeout.
      hold_reason_ = "waiting for tf: " + tf_problem_;
      controller_->hold(ros::Time::now().toSec());
      publishStop();
      publishStatus();
      return;
    }
    const sim::MotionLimit limit = safetyLimit();
    if (limit != sim::MotionLimit::None)
      ROS_WARN_THROTTLE(2.0, "%s: holding: %s", kNode, hold_reason_.c_str());
    const sim::BodyVelocity v = controller_->update(robot, ros::Time::now().toSec(), limit);
    if (controller_->state() == sim::FollowerState::Following)
    {
      geometry_msgs::Twist cmd;
      cmd.linear.x = v.linear;
      cmd.angular.z = v.angular;
      cmd_pub_.publish(cmd);
      last_command_ = v;
      stopped_ = false;
    }
    else
    {
      publishStop();
      if (controller_->state() == sim::FollowerState::Blocked)
        ROS_WARN("%s: %s%s", kNode, controller_->message().c_str(),
                 hold_reason_.empty() ? "" : (" (" + hold_reason_ + ")").c_str());
      else
        ROS_INFO("%s: %s", kNode, controller_->message().c_str());
    }
    publishStatus();
  }
  catch (const std::exception& e)
  {
    ROS_ERROR_THROTTLE(1.0, "%s: control step failed: %s", kNode, e.what());
    publishStop();
  }
}

void PathFollowerRos::publishStop()
{
  cmd_pub_.publish(geometry_msgs::Twist());
  last_command_ = sim::BodyVelocity();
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
  s.message = controller_->message();
  const sim::FollowerState state = controller_->state();
  if (state == sim::FollowerState::Following && !hold_reason_.empty())
    s.message = "holding: " + hold_reason_;
  else if (state == sim::FollowerState::Blocked && !hold_reason_.empty())
    s.message += " (" + hold_reason_ + ")";
  s.stop_reason = state == sim::FollowerState::Idle ? stop_reason_
                  : state == sim::FollowerState::Arrived ? std::string()
                                                         : hold_reason_;
  s.scan_age = scan_guard_ ? scan_guard_->age(ros::Time::now().toSec()) : std::numeric_limits<double>::quiet_NaN();
  s.obstacle_range = obstacle_ahead_;
  status_pub_.publish(s);
}

// ---- diagnostics (rules in docs/ros_api.md) ---------------------------------------------------------------------

void PathFollowerRos::diagScan(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  using diagnostic_msgs::DiagnosticStatus;
  if (!scan_guard_)
  {
    stat.summary(DiagnosticStatus::WARN, "safety stop off (~obstacle_stop_distance 0): the lidar is not read");
    return;
  }
  const double age = scan_guard_->age(ros::Time::now().toSec());
  stat.add("topic", scan_sub_.getTopic());
  stat.add("age (s)", fixedDecimal(age, 2));
  stat.add("scan_timeout (s)", fixedDecimal(limits_.scan_timeout, 2));
  stat.add("nearest ahead (m)", fixedDecimal(obstacle_ahead_, 2));
  if (!scan_problem_.empty())
    stat.add("last scan not used", scan_problem_);
  if (age > limits_.scan_timeout)
    stat.summary(DiagnosticStatus::ERROR, "no scan for " + fixedDecimal(age, 2) + " s: the robot is held still");
  else if (!scan_problem_.empty())
    stat.summary(DiagnosticStatus::WARN, "the last scan could not be used: " + scan_problem_);
  else if (age > 0.5 * limits_.scan_timeout)
    stat.summary(DiagnosticStatus::WARN, "scan " + fixedDecimal(age, 2) + " s old, over half of ~scan_timeout");
  else
    stat.summary(DiagnosticStatus::OK, "scan " + fixedDecimal(age, 2) + " s old");
}

void PathFollowerRos::diagTf(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  using diagnostic_msgs::DiagnosticStatus;
  const std::string frame = path_frame_.empty() ? global_frame_ : path_frame_;
  double age = -1.0;
  std::string problem;
  try
  {
    const geometry_msgs::TransformStamped t = tf_buffer_.lookupTransform(frame, base_frame_, ros::Time(0));
    age = t.header.stamp.isZero() ? 0.0 : std::max(0.0, (ros::Time::now() - t.header.stamp).toSec());
  }
  catch (const tf2::TransformException& e)
  {
    problem = e.what();
  }
  stat.add("transform", frame + " -> " + base_frame_);
  stat.add("transform_tolerance (s)", fixedDecimal(transform_tolerance_, 2));
  if (age < 0.0)
  {
    stat.add("error", problem);
    stat.summary(DiagnosticStatus::ERROR, "no transform " + frame + " -> " + base_frame_);
    return;
  }
  stat.add("age (s)", fixedDecimal(age, 2));
  if (transform_tolerance_ > 0.0 && age > transform_tolerance_)
    stat.summary(DiagnosticStatus::ERROR, "transform " + fixedDecimal(age, 2) + " s old: a path is not driven");
  else if (transform_tolerance_ > 0.0 && age > 0.5 * transform_tolerance_)
    stat.summary(DiagnosticStatus::WARN, "transform " + fixedDecimal(age, 2) + " s old, over half of ~transform_tolerance");
  else
    stat.summary(DiagnosticStatus::OK, "transform " + fixedDecimal(age, 2) + " s old");
}

void PathFollowerRos::diagFollower(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  using diagnostic_msgs::DiagnosticStatus;
  const sim::FollowerState state = controller_->state();
  stat.add("state", stateName(state));
  stat.add("message", controller_->message());
  stat.add("path from", path_owner_.empty() ? "-" : path_owner_);
  stat.add("poses", static_cast<int>(controller_->numPoints()));
  stat.add("distance remaining (m)", fixedDecimal(controller_->distanceRemaining(), 2));
  if (state == sim::FollowerState::Blocked)
    stat.summary(DiagnosticStatus::ERROR, controller_->message());
  else if (state == sim::FollowerState::Idle && !stop_reason_.empty())
    stat.summary(DiagnosticStatus::WARN, "stopped: " + stop_reason_);
  else if (state == sim::FollowerState::Following && !hold_reason_.empty())
    stat.summary(DiagnosticStatus::WARN, "holding: " + hold_reason_);
  else
    stat.summary(DiagnosticStatus::OK, std::string(stateName(state)) + ": " + controller_->message());
}
}  // namespace lifelong_nav
