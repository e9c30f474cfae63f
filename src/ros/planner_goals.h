/// @file planner_goals.h
/// What dqn_planner needs to turn a navigate goal into a route beyond "from the node the robot is at"
/// (docs/ros_api.md, "Goals" and "Off the graph"): where the robot is (tf), what the lidar sees now (the scan the
/// follower uses) and the occupancy grid on `map`, so that a robot off the graph first drives straight to the nearest
/// node it can reach collision-free; pose goals in any tf frame, waypoint goals and a final yaw; and why the follower
/// holds the robot, for the goal's result. The geometry and the routes are the ROS-free core's (free_space.h,
/// goal_routes.h); this class only gathers the data.
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <lifelong_nav/FollowerStatus.h>
#include <lifelong_nav/NavigateAction.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <ros/spinner.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "lifelong_nav/free_space.h"
#include "lifelong_nav/goal_routes.h"
#include "lifelong_nav/planner_service.h"

namespace lifelong_nav
{
class PlannerGoals
{
public:
  PlannerGoals(const ros::NodeHandle& nh, const ros::NodeHandle& pnh, tf2_ros::Buffer& tf, const std::string& node);
  ~PlannerGoals();

  /// Read ~footprint_radius, ~clearance_margin, ~scan_max_age (config/dqn_planner.yaml) and subscribe `scan` and
  /// `map`. Logs a FATAL and returns false for a value it cannot use.
  bool init(const std::string& global_frame, const std::string& base_frame);

  /// How a goal ends beyond its node: a straight drive on to a pose, then a turn on the spot to a yaw. Kept with a
  /// drive, so that a detour around a blocked corridor ends the same way (planner_blocked.cpp).
  struct GoalEnd
  {
    bool to_pose = false;    ///< from the goal's node straight on to `pose`
    Point2 pose;             ///< map frame
    bool final_yaw = false;  ///< end with a turn on the spot to `yaw` (the path's last pose is repeated)
    double yaw = 0.0;        ///< rad, map frame
  };

  /// A route and how to drive it.
  struct GoalPlan
  {
    PlannedRoute route;
    bool retracing = false;  ///< the drive back to the node the robot had left, the way it came
    GoalEnd end;
  };

  /// Append `end` to a route that ends at the goal's node: the pose, then the final turn (and say so in its message).
  static void finishRoute(PlannedRoute& route, const GoalEnd& end);

  /// The route of a navigate goal (or, with `from_robot` false, of a plan request: a named start is taken as it is).
  /// The robot's start: the node within `node_tolerance` of its pose; else, off the graph, the way back to
  /// `last_node` when `retrace` is still usable (retraceUsable), else the nearest node reachable in a straight line
  /// (nearestReachableNode); never a remembered node the robot is not at. With no pose at all the goal is refused.
  GoalPlan plan(const NavigateGoal& goal, const RoutePlanner& planner, const std::string& last_node,
                const std::vector<Point2>& retrace, double node_tolerance, bool from_robot = true);

  /// The drive has ended (cancelled, preempted, blocked, arrived) with `message`: where the robot stood, so that a
  /// later goal can tell whether the way back still starts there.
  void noteDriveEnded(bool success, const std::string& message);
  /// A goal refused before it was driven.
  void noteRefused(const std::string& message)
  {
    last_outcome_ = message;
    last_outcome_ok_ = false;
  }
  const std::string& lastOutcome() const
  {
    return last_outcome_;
  }
  bool lastOutcomeOk() const
  {
    return last_outcome_ok_;
  }

  /// A status of the follower about the path being driven: keeps why it holds the robot (FollowerStatus.stop_reason).
  void noteFollowerStatus(const FollowerStatus& status);
  /// Why the follower held the robot at its last status of this drive; empty when it drove.
  const std::string& holdReason() const
  {
    return hold_reason_;
  }
  /// `message` naming why the follower held the robot, when it did and the message does not say so already.
  std::string withHoldReason(const std::string& message) const;

  /// Turn the path's last pose to `yaw` (the repeated pose of appendFinalTurn).
  static void setFinalYaw(nav_msgs::Path& path, double yaw);

  /// A pose in any frame into the global frame by tf2 (at its stamp, else the latest); false with `error` set.
  bool toGlobal(const geometry_msgs::PoseStamped& pose, Point2& xy, double& yaw, bool& has_yaw, std::string& error);

  /// The robot's pose in the global frame (latest tf), with the transform's age in s; false with `error` set.
  bool robotPose(Point2& xy, double& age, std::string& error);

private:
  void onScan(const sensor_msgs::LaserScan::ConstPtr& msg);
  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg);
  /// The scan's returns and the grid in the global frame, for one decision. False (with `error`) without a fresh
  /// scan or a transform for it.
  bool freeSpace(std::vector<Point2>& points, OccupancyGrid2D& grid, bool& has_grid, FreeSpaceView& view,
                 std::string& error);
  /// freeSpace() for one goal, kept where its view points (not copied).
  struct Space
  {
    std::vector<Point2> points;
    OccupancyGrid2D grid;
    bool has_grid = false;
    FreeSpaceView view;
    std::string error;
    bool known = false;
  };
  // plan()'s steps; each returns the refusal ("" when it goes on).
  std::string goalEnd(const NavigateGoal& goal, const TopoMap& map, const Space& space, RouteRequest& req,
                      GoalPlan& out, PoseGoalNode& pose_node);
  std::string waitForRobotPose(Point2& robot);
  std::string robotStart(const TopoMap& map, const Point2& robot, const std::string& last_node,
                         const std::vector<Point2>& retrace, double node_tolerance, Space& space, RouteRequest& req,
                         GoalPlan& out, std::vector<Point2>& lead_in, std::string& lead_message);

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer& tf_;
  std::string node_, global_frame_, base_frame_;
  double footprint_radius_ = 0.105, clearance_margin_ = 0.05, scan_max_age_ = 1.0;
  // The scan and the grid come in on a spinner of their own, so that a goal waiting for a first scan (a planner just
  // restarted) does not hold up the callback that brings it; sensor_mutex_ guards what they write.
  ros::CallbackQueue sensor_queue_;
  std::unique_ptr<ros::AsyncSpinner> sensor_spinner_;
  std::mutex sensor_mutex_;
  ros::Subscriber scan_sub_, map_sub_;
  sensor_msgs::LaserScan::ConstPtr scan_;
  nav_msgs::OccupancyGrid::ConstPtr map_;
  OccupancyGrid2D grid_;  ///< map_ in its own frame (origin from its info)
  bool stopped_known_ = false;
  Point2 stopped_at_;
  std::string hold_reason_;
  std::string last_outcome_;
  bool last_outcome_ok_ = true;
};
}  // namespace lifelong_nav
