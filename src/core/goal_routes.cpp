#include "lifelong_nav/goal_routes.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lifelong_nav/evaluation.h"
#include "lifelong_nav/route.h"
#include "lifelong_nav/text.h"

namespace lifelong_nav
{
namespace
{
std::string joined(const TopoMap& map, const std::vector<int>& path)
{
  std::string s;
  for (const std::string& n : stateNames(map, path))
    s += (s.empty() ? "" : " ") + n;
  return s;
}

bool samePoint(const Point2& a, const Point2& b)
{
  return std::fabs(a.x - b.x) < 1e-9 && std::fabs(a.y - b.y) < 1e-9;
}
}  // namespace

WaypointRoute waypointRoute(const RoutePlanner& planner, int start, int waypoint)
{
  const TopoMap& map = planner.map();
  WaypointRoute best;
  double best_length = 0.0;
  int best_goal = -1;
  for (int d : map.goals())
  {
    const Rollout ro = planner.route(start, d);
    if (!ro.success())
      continue;
    const auto at = std::find(ro.path.begin(), ro.path.end(), waypoint);
    if (at == ro.path.end())
      continue;
    std::vector<int> prefix(ro.path.begin(), at + 1);
    const double length = routeLength(map, prefix);
    if (best_goal < 0 || length < best_length - kOptimalToleranceM)
    {
      best.node_path = std::move(prefix);
      best_length = length;
      best_goal = d;
    }
  }
  const std::string to = " from " + map.stateName(start) + " to the waypoint " + map.stateName(waypoint);
  if (best_goal >= 0)
  {
    best.by_model = true;
    best.message = "the model's route" + to + " (its route towards " + map.stateName(best_goal) + ", cut at " +
                   map.stateName(waypoint) + "): " + joined(map, best.node_path);
    return best;
  }
  best.node_path = planner.distances().path(start, waypoint);
  best.message = "the shortest route" + to + " (no route of the model to a destination passes it; the shortest needs "
                 "no learning): " + joined(map, best.node_path);
  return best;
}

std::vector<Point2> restOfPolyline(const std::vector<Point2>& line, const Point2& at)
{
  if (line.empty())
    return {};
  size_t start = line.size() - 1;
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 1; k < line.size(); ++k)
  {
    const double dx = line[k].x - line[k - 1].x, dy = line[k].y - line[k - 1].y;
    const double len2 = dx * dx + dy * dy;
    const double t =
        len2 > 0 ? std::max(0.0, std::min(1.0, ((at.x - line[k - 1].x) * dx + (at.y - line[k - 1].y) * dy) / len2)) :
                   0;
    const double d = std::hypot(line[k - 1].x + t * dx - at.x, line[k - 1].y + t * dy - at.y);
    if (d < best)
    {
      best = d;
      start = k;
    }
  }
  return std::vector<Point2>(line.begin() + static_cast<long>(start), line.end());
}

bool retraceUsable(const std::vector<Point2>& retrace, const Point2& node_pose, const Point2& stopped_at,
                   const Point2& robot, double tolerance)
{
  return !retrace.empty() && samePoint(retrace.back(), node_pose) &&
         std::hypot(robot.x - stopped_at.x, robot.y - stopped_at.y) <= tolerance;
}

void prependLeadIn(PlannedRoute& route, const std::vector<Point2>& lead_in)
{
  if (route.poses.empty() || route.node_path.empty())
    return;
  std::vector<Point2> in = lead_in;
  while (!in.empty() && samePoint(in.back(), route.poses.front()))
    in.pop_back();
  // The first node twice: the lead-in is a leg of its own (leg 1, from off the graph to that node), so that no edge
  // of the map is taken for the way the robot drives onto it.
  route.node_path.insert(route.node_path.begin(), route.node_path.front());
  for (size_t& leg : route.pose_leg)
    ++leg;
  route.poses.insert(route.poses.begin(), in.begin(), in.end());
  route.pose_leg.insert(route.pose_leg.begin(), in.size(), 1);
}

void appendPose(PlannedRoute& route, const Point2& pose)
{
  if (route.node_path.empty() || route.poses.empty())
    return;
  route.node_path.push_back(route.node_path.back());
  route.poses.push_back(pose);
  route.pose_leg.push_back(route.node_path.size() - 1);
}

void appendFinalTurn(PlannedRoute& route)
{
  if (route.node_path.empty() || route.poses.empty())
    return;
  if (route.node_path.size() == 1)
  {
    route.node_path.push_back(route.node_path.front());
    route.pose_leg.assign(route.poses.size(), 1);
  }
  route.poses.push_back(route.poses.back());
  route.pose_leg.push_back(route.pose_leg.back());
}

PoseGoalNode poseGoalNode(const TopoMap& map, const Point2& pose, const FreeSpaceView& view, size_t max_tries)
{
  PoseGoalNode out;
  std::vector<std::pair<double, int>> by_distance;
  for (int s = 0; s < map.numNodes(); ++s)
    by_distance.emplace_back(std::hypot(map.node(s).x - pose.x, map.node(s).y - pose.y), s);
  std::sort(by_distance.begin(), by_distance.end());
  if (by_distance.empty())
    return out;
  std::string first_block;
  for (size_t k = 0; k < std::min(max_tries, by_distance.size()); ++k)
  {
    const auto [d, s] = by_distance[k];
    const SegmentCheck c = checkSegment({ map.node(s).x, map.node(s).y }, pose, view);
    if (c.clear)
    {
      out.node = s;
      out.to_pose = true;
      out.distance = d;
      out.message = "to " + printable(map.node(s).name) + ", the nearest node from which the pose (" + fixedDecimal(pose.x, 2) +
                    ", " + fixedDecimal(pose.y, 2) + ") is reached in a straight line, then " + fixedDecimal(d, 2) + " m to it";
      return out;
    }
    if (k == 0)
      first_block = c.describe();
  }
  out.node = by_distance.front().second;
  out.distance = by_distance.front().first;
  out.message = "to " + printable(map.node(out.node).name) + ", the nearest node to the pose (" + fixedDecimal(pose.x, 2) +
                ", " + fixedDecimal(pose.y, 2) + "), " + fixedDecimal(out.distance, 2) +
                " m from it; not on to the pose: no straight drive to it is known to be clear (from " +
                printable(map.node(out.node).name) + ": " + first_block + ")";
  return out;
}
}  // namespace lifelong_nav
