/// @file goal_routes.h
/// Goals beyond "a destination from the node the robot is at" (docs/ros_api.md, "Goals" and "Off the graph"),
/// ROS-free: routes to a waypoint with the learned model, the way onto the graph for a robot that is off it, and
/// pose goals (a node, then the pose itself, then its yaw).
#pragma once

#include <string>
#include <vector>

#include "lifelong_nav/free_space.h"
#include "lifelong_nav/planner_service.h"

namespace lifelong_nav
{
/// A route to a waypoint (the model has no output for a waypoint goal): the model's greedy routes from `start` to
/// every destination are played; of those that reach their destination through `waypoint`, the one whose part up to
/// it is shortest in metres (ties: the destination first in file order) is cut there. When none passes it, the
/// shortest route by length (ShortestPaths, the one route that needs no learning). Both ends are included.
struct WaypointRoute
{
  std::vector<int> node_path;
  std::string message;
  bool by_model = false;  ///< cut from the model's route to a destination (else the shortest route)
};
WaypointRoute waypointRoute(const RoutePlanner& planner, int start, int waypoint);

/// The rest of the polyline `line` past the point of it nearest to `at`: from the far end of the segment that point
/// lies on (a robot stopped part-way along a corridor drives on along it, never back over the segment it is on).
/// Empty for an empty line; the last point alone for a line of one point.
std::vector<Point2> restOfPolyline(const std::vector<Point2>& line, const Point2& at);

/// Whether `retrace` (the way back to the node last passed, retraceToLastNode) is still the way back from where the
/// robot is: it is non-empty, it ends at `node_pose`, and the robot stands within `tolerance` of `stopped_at`, where
/// it was when its drive ended (a robot moved since, teleported or pushed, is not on that way any more).
bool retraceUsable(const std::vector<Point2>& retrace, const Point2& node_pose, const Point2& stopped_at,
                   const Point2& robot, double tolerance);

/// `route` driven from off its first node: the `lead_in` poses (from the robot's pose to, but not including, the
/// first node's pose; one equal to it at the end is dropped) are driven first, as a leg of their own: node_path starts
/// with the first node twice, the lead-in and that node's pose are on leg 1 and every later leg is one more (a route
/// of one node becomes that node twice, every pose on leg 1, as the drive back to a node left mid-leg is).
void prependLeadIn(PlannedRoute& route, const std::vector<Point2>& lead_in);

/// `route` driven on past its last node to `pose` (a pose goal): node_path ends with that node twice, the pose is
/// on that last leg.
void appendPose(PlannedRoute& route, const Point2& pose);

/// The route ends with a turn on the spot: its last pose is repeated (the path follower's rule, docs/ros_api.md:
/// a path whose last two poses share a position ends facing the last pose's orientation). A route of one node
/// becomes that node twice.
void appendFinalTurn(PlannedRoute& route);

/// Where a pose goal leaves the graph: the nearest node to `pose` from which a straight drive to it is clear
/// (checkSegment; at most `max_tries` nodes by distance), else the nearest node, with `to_pose` false.
struct PoseGoalNode
{
  int node = -1;
  bool to_pose = false;  ///< the straight drive from `node` to the pose is clear
  double distance = 0.0; ///< m from `node` to the pose
  std::string message;
};
PoseGoalNode poseGoalNode(const TopoMap& map, const Point2& pose, const FreeSpaceView& view, size_t max_tries = 16);
}  // namespace lifelong_nav
