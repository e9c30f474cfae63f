#include "planner_goals.h"

#include <tf2/LinearMath/Quaternion.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2/exceptions.h>

#include <cmath>

#include "lifelong_nav/sim/follower_controller.h"
#include "lifelong_nav/text.h"
#include "ros_geometry.h"
#include "ros_params.h"

namespace lifelong_nav
{
namespace
{
constexpr double kPoseWait = 0.5;  // s (wall) a goal waits for the robot's transform, or a scan, before it is refused

tf2::Transform toTf(const geometry_msgs::Transform& t)
{
  return tf2::Transform(tf2::Quaternion(t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w),
                        tf2::Vector3(t.translation.x, t.translation.y, t.translation.z));
}

/// A lookup at `stamp` (zero: the latest), else the latest.
geometry_msgs::TransformStamped lookup(tf2_ros::Buffer& tf, const std::string& target, const std::string& source,
                                       const ros::Time& stamp)
{
  if (!stamp.isZero())
  {
    try
    {
      return tf.lookupTransform(target, source, stamp);
    }
    catch (const tf2::TransformException&)
    {
    }
  }
  return tf.lookupTransform(target, source, ros::Time(0));
}
}  // namespace

PlannerGoals::PlannerGoals(const ros::NodeHandle& nh, const ros::NodeHandle& pnh, tf2_ros::Buffer& tf,
                           const std::string& node)
  : nh_(nh), pnh_(pnh), tf_(tf), node_(node)
{
}

bool PlannerGoals::init(const std::string& global_frame, const std::string& base_frame)
{
  global_frame_ = global_frame;
  base_frame_ = base_frame;
  const char* n = node_.c_str();
  if (!readNumber(pnh_, "footprint_radius", footprint_radius_, n, 0.0, false, 10.0) ||
      !readNumber(pnh_, "clearance_margin", clearance_margin_, n, 0.0, true, 10.0) ||
      !readNumber(pnh_, "scan_max_age", scan_max_age_, n, 0.0, false, 3600.0))
    return false;
  ros::NodeHandle sensors(nh_);
  sensors.setCallbackQueue(&sensor_queue_);
  scan_sub_ = sensors.subscribe("scan", 1, &PlannerGoals::onScan, this);
  map_sub_ = sensors.subscribe("map", 1, &PlannerGoals::onMap, this);
  sensor_spinner_.reset(new ros::AsyncSpinner(1, &sensor_queue_));
  sensor_spinner_->start();
  return true;
}

PlannerGoals::~PlannerGoals()
{
  if (sensor_spinner_)
    sensor_spinner_->stop();
}

void PlannerGoals::onScan(const sensor_msgs::LaserScan::ConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(sensor_mutex_);
  scan_ = msg;
}

void PlannerGoals::onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg)
{
  OccupancyGrid2D g;
  g.resolution = msg->info.resolution;
  g.origin = { msg->info.origin.position.x, msg->info.origin.position.y };
  g.origin_yaw = yawOf(msg->info.origin.orientation);
  g.width = static_cast<int>(msg->info.width);
  g.height = static_cast<int>(msg->info.height);
  g.cells = msg->data;
  try
  {
    g.validate();
  }
  catch (const std::exception& e)
  {
    ROS_WARN("%s: occupancy grid on %s ignored: %s", node_.c_str(), map_sub_.getTopic().c_str(), e.what());
    return;
  }
  std::lock_guard<std::mutex> lock(sensor_mutex_);
  map_ = msg;
  grid_ = std::move(g);
}

bool PlannerGoals::robotPose(Point2& xy, double& age, std::string& error)
{
  try
  {
    const geometry_msgs::TransformStamped t = tf_.lookupTransform(global_frame_, base_frame_, ros::Time(0));
    xy = { t.transform.translation.x, t.transform.translation.y };
    age = t.header.stamp.isZero() ? 0.0 : std::max(0.0, (ros::Time::now() - t.header.stamp).toSec());
    if (!std::isfinite(xy.x) || !std::isfinite(xy.y))
    {
      error = "the transform " + global_frame_ + " -> " + base_frame_ + " is not finite";
      return false;
    }
    return true;
  }
  catch (const tf2::TransformException& e)
  {
    error = e.what();
    return false;
  }
}

bool PlannerGoals::toGlobal(const geometry_msgs::PoseStamped& pose, Point2& xy, double& yaw, bool& has_yaw,
                            std::string& error)
{
  const geometry_msgs::Quaternion& q = pose.pose.orientation;
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  has_yaw = std::isfinite(norm) && norm > 1e-6;
  const geometry_msgs::Point& p = pose.pose.position;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
  {
    error = "the pose's position is not finite";
    return false;
  }
  const std::string frame = pose.header.frame_id.empty() ? global_frame_ : pose.header.frame_id;
  tf2::Transform in(has_yaw ? tf2::Quaternion(q.x / norm, q.y / norm, q.z / norm, q.w / norm)
                            : tf2::Quaternion(0.0, 0.0, 0.0, 1.0),
                    tf2::Vector3(p.x, p.y, p.z));
  if (frame != global_frame_)
  {
    try
    {
      in = toTf(lookup(tf_, global_frame_, frame, pose.header.stamp).transform) * in;
    }
    catch (const tf2::TransformException& e)
    {
      error = "the pose's frame " + printable(frame) + " cannot be transformed into " + global_frame_ + ": " +
              e.what();
      return false;
    }
  }
  xy = { in.getOrigin().x(), in.getOrigin().y() };
  yaw = yawOf(in.getRotation());
  return true;
}

bool PlannerGoals::freeSpace(std::vector<Point2>& points, OccupancyGrid2D& grid, bool& has_grid, FreeSpaceView& view,
                             std::string& error)
{
  has_grid = false;
  view.clearance = footprint_radius_ + clearance_margin_;
  sensor_msgs::LaserScan::ConstPtr scan;
  nav_msgs::OccupancyGrid::ConstPtr map;
  {
    std::lock_guard<std::mutex> lock(sensor_mutex_);
    scan = scan_;
    map = map_;
    if (map)
      grid = grid_;
  }
  if (map)
  {
    const std::string frame = map->header.frame_id.empty() ? global_frame_ : map->header.frame_id;
    bool ok = true;
    if (frame != global_frame_)
    {
      try
      {
        const tf2::Transform t = toTf(lookup(tf_, global_frame_, frame, ros::Time(0)).transform);
        const tf2::Vector3 o = t * tf2::Vector3(grid.origin.x, grid.origin.y, 0.0);
        grid.origin = { o.x(), o.y() };
        grid.origin_yaw += yawOf(t.getRotation());
      }
      catch (const tf2::TransformException& e)
      {
        ok = false;
        ROS_WARN_THROTTLE(5.0, "%s: the occupancy grid's frame %s is not related to %s (%s): checking on the scan "
                               "alone", node_.c_str(), frame.c_str(), global_frame_.c_str(), e.what());
      }
    }
    has_grid = ok;
  }
  view.grid = has_grid ? &grid : nullptr;
  if (!scan)
  {
    error = "no scan received on " + scan_sub_.getTopic();
    return false;
  }
  const double age = (ros::Time::now() - scan->header.stamp).toSec();
  if (scan->header.stamp.isZero() || age > scan_max_age_)
  {
    error = "the newest scan on " + scan_sub_.getTopic() + " is " + fixedDecimal(age, 2) + " s old (~scan_max_age " +
            fixedDecimal(scan_max_age_, 2) + " s)";
    return false;
  }
  const std::string frame = scan->header.frame_id.empty() ? base_frame_ : scan->header.frame_id;
  try
  {
    const geometry_msgs::TransformStamped t = lookup(tf_, global_frame_, frame, scan->header.stamp);
    const sim::Pose2D scanner = poseOf(t);
    points.clear();
    for (const sim::Point2D& p : sim::scanPoints(readingsOf(*scan), scanner))
      points.push_back({ p.x, p.y });
    view.scan_points = &points;
    view.scan_origin = { scanner.x, scanner.y };
    view.scan_range = scan->range_max;
    return true;
  }
  catch (const std::exception& e)
  {
    error = "the newest scan cannot be placed in " + global_frame_ + ": " + e.what();
    return false;
  }
}

PlannerGoals::GoalPlan PlannerGoals::plan(const NavigateGoal& goal, const RoutePlanner& planner,
                                          const std::string& last_node, const std::vector<Point2>& retrace,
                                          double node_tolerance, bool from_robot)
{
  const TopoMap& map = planner.map();
  GoalPlan out;
  if (from_robot)
    hold_reason_.clear();  // a new drive (a plan request leaves the one being driven as it is)
  auto refuse = [&](const std::string& why) {
    out.route = PlannedRoute();
    out.route.message = why;
    return out;
  };
  Space space;
  space.known = freeSpace(space.points, space.grid, space.has_grid, space.view, space.error);
  RouteRequest req;
  req.goal = goal.goal;
  req.start = goal.start;
  req.from_robot = from_robot;
  PoseGoalNode pose_node;
  std::string refusal = goalEnd(goal, map, space, req, out, pose_node);
  if (!refusal.empty())
    return refuse(refusal);
  std::vector<Point2> lead_in;
  std::string lead_message;
  if (from_robot || goal.start.empty())
  {
    Point2 robot;
    refusal = waitForRobotPose(robot);
    if (refusal.empty())
      refusal = robotStart(map, robot, last_node, retrace, node_tolerance, space, req, out, lead_in, lead_message);
    if (!refusal.empty())
      return refuse(refusal);
  }
  out.route = planRoute(planner, req);
  PlannedRoute& route = out.route;
  if (!route.success)
    return out;
  if (!lead_in.empty())
  {
    const bool back_only = route.node_path.size() == 1;
    prependLeadIn(route, lead_in);
    route.message = back_only && out.retracing ? lead_message : lead_message + ", then " + route.message;
    // Only the drive back to the node just left is a retrace (its rest is the way back, should it stop again).
    out.retracing = out.retracing && back_only;
  }
  if (goal.use_pose)
    route.message += "; pose goal: " + pose_node.message;
  finishRoute(route, out.end);
  return out;
}

std::string PlannerGoals::goalEnd(const NavigateGoal& goal, const TopoMap& map, const Space& space, RouteRequest& req,
                                  GoalPlan& out, PoseGoalNode& pose_node)
{
  // The goal: a node by name, or a pose (transformed into the map frame) and the node nearest to it.
  if (goal.use_pose)
  {
    Point2 pose_xy;
    double yaw = 0.0;
    bool has_yaw = false;
    std::string error;
    if (!toGlobal(goal.pose, pose_xy, yaw, has_yaw, error))
      return "pose goal refused: " + error;
    pose_node = poseGoalNode(map, pose_xy, space.view);
    if (pose_node.node < 0)
      return "pose goal refused: map " + printable(map.name()) + " has no node";
    req.goal = map.stateName(pose_node.node);
    out.end.to_pose = pose_node.to_pose;
    out.end.pose = pose_xy;
    out.end.final_yaw = has_yaw;
    out.end.yaw = yaw;
  }
  if (goal.use_yaw)
  {
    if (!std::isfinite(goal.yaw))
      return "the goal's yaw is not finite";
    out.end.final_yaw = true;
    out.end.yaw = goal.yaw;
  }
  return "";
}

std::string PlannerGoals::waitForRobotPose(Point2& robot)
{
  double age = 0.0;
  std::string error;
  // Just after start-up the transform chain may not have a common time yet: wait for it a moment (wall time,
  // so that a stalled sim clock cannot hang the goal) before refusing.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(kPoseWait);
  bool known = robotPose(robot, age, error);
  while (!known && ros::ok() && ros::WallTime::now() < give_up)
  {
    ros::WallDuration(0.02).sleep();
    known = robotPose(robot, age, error);
  }
  if (known)
    return "";
  return "the robot's pose is unknown (no transform " + global_frame_ + " -> " + base_frame_ + ": " + error +
         "), so is the node it is at: not driven";
}

std::string PlannerGoals::robotStart(const TopoMap& map, const Point2& robot, const std::string& last_node,
                                     const std::vector<Point2>& retrace, double node_tolerance, Space& space,
                                     RouteRequest& req, GoalPlan& out, std::vector<Point2>& lead_in,
                                     std::string& lead_message)
{
  // The start: the robot's node, the way back to the node it left, or the nearest node it can reach.
  req.robot_state = nearestNode(map, robot.x, robot.y, node_tolerance);
  if (req.robot_state >= 0)
    return "";
  const int last = map.find(last_node);
  const bool last_ok = last >= 0 && last < map.numNodes();
  if (last_ok && retraceUsable(retrace, { map.node(last).x, map.node(last).y }, stopped_at_, robot, node_tolerance) &&
      stopped_known_)
  {
    // Stopped mid-leg: the way it came is known to be free.
    req.robot_state = last;
    lead_in.push_back(robot);
    lead_in.insert(lead_in.end(), retrace.begin(), retrace.end());
    lead_message = "back to " + map.stateName(last) + ", which the robot had left, the way it came";
    out.retracing = true;
    return "";
  }
  // A planner just (re)started may not have its first scan yet: wait for one a moment (wall time).
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(kPoseWait);
  while (!space.known && ros::ok() && ros::WallTime::now() < give_up)
  {
    ros::WallDuration(0.02).sleep();
    space.known = freeSpace(space.points, space.grid, space.has_grid, space.view, space.error);
  }
  if (!space.known)
  {
    const int nearest = nearestNode(map, robot.x, robot.y, 1e18);
    return "the robot is off the graph, " +
           fixedDecimal(std::hypot(map.node(nearest).x - robot.x, map.node(nearest).y - robot.y), 2) +
           " m from the nearest node " + printable(map.node(nearest).name) +
           ", and no straight drive to a node can be checked: " + space.error;
  }
  const GraphEntry entry = nearestReachableNode(map, robot, space.view);
  if (entry.node < 0)
    return entry.message +
           (space.has_grid ? "" : " (no occupancy grid on " + map_sub_.getTopic() + ": checked on the scan alone)");
  req.robot_state = entry.node;
  lead_in.push_back(robot);
  lead_message = entry.message;
  return "";
}

void PlannerGoals::finishRoute(PlannedRoute& route, const GoalEnd& end)
{
  if (end.to_pose)
    appendPose(route, end.pose);
  if (end.final_yaw)
  {
    appendFinalTurn(route);
    route.message += "; ending at yaw " + fixedDecimal(end.yaw, 2) + " rad";
  }
}

void PlannerGoals::noteDriveEnded(bool success, const std::string& message)
{
  last_outcome_ = message;
  last_outcome_ok_ = success;
  double age = 0.0;
  std::string error;
  stopped_known_ = robotPose(stopped_at_, age, error);
}

void PlannerGoals::noteFollowerStatus(const FollowerStatus& status)
{
  hold_reason_ = status.state == FollowerStatus::ARRIVED ? std::string() : status.stop_reason;
}

std::string PlannerGoals::withHoldReason(const std::string& message) const
{
  if (hold_reason_.empty() || message.find(hold_reason_) != std::string::npos)
    return message;
  return message + " (the follower was holding the robot: " + hold_reason_ + ")";
}

void PlannerGoals::setFinalYaw(nav_msgs::Path& path, double yaw)
{
  if (path.poses.empty())
    return;
  path.poses.back().pose.orientation = quaternionOfYaw(yaw);
}
}  // namespace lifelong_nav
