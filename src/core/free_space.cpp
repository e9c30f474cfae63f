#include "lifelong_nav/free_space.h"

#include <algorithm>
#include <cmath>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/text.h"

namespace lifelong_nav
{
namespace
{
/// Distance along a–b of the projection of p, clamped to the segment.
double alongSegment(const Point2& p, const Point2& a, const Point2& b)
{
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  if (len2 <= 0.0)
    return 0.0;
  const double t = std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0);
  return t * std::sqrt(len2);
}

SegmentCheck blocked(double along, const Point2& at, const std::string& what)
{
  SegmentCheck c;
  c.clear = false;
  c.along = along;
  c.at = at;
  c.what = what;
  return c;
}
}  // namespace

double pointSegmentDistance(const Point2& p, const Point2& a, const Point2& b)
{
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

void OccupancyGrid2D::validate() const
{
  if (!std::isfinite(resolution) || resolution <= 0.0)
    throw ArgumentError("occupancy grid resolution must be finite and > 0, got " + std::to_string(resolution));
  if (!std::isfinite(origin.x) || !std::isfinite(origin.y) || !std::isfinite(origin_yaw))
    throw ArgumentError("occupancy grid origin is not finite");
  if (width < 0 || height < 0 ||
      cells.size() != static_cast<size_t>(width) * static_cast<size_t>(height))
    throw ArgumentError("occupancy grid of " + std::to_string(width) + " x " + std::to_string(height) +
                        " cells carries " + std::to_string(cells.size()) + " values");
}

std::string SegmentCheck::describe() const
{
  if (clear)
    return "clear";
  if (what == "no usable scan")
    return "not checked: no usable scan";
  return "blocked " + fixedDecimal(along, 2) + " m along it by " + what + " at (" + fixedDecimal(at.x, 2) + ", " + fixedDecimal(at.y, 2) + ")";
}

SegmentCheck checkSegmentAgainstPoints(const Point2& a, const Point2& b, const std::vector<Point2>& points,
                                       double clearance)
{
  SegmentCheck best;
  for (const Point2& p : points)
  {
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      continue;
    if (pointSegmentDistance(p, a, b) > clearance)
      continue;
    const double along = alongSegment(p, a, b);
    if (best.clear || along < best.along)
      best = blocked(along, p, "an obstacle seen by the lidar");
  }
  return best;
}

SegmentCheck checkSegmentAgainstGrid(const Point2& a, const Point2& b, const OccupancyGrid2D& grid, double clearance)
{
  // Into the grid's own axes: cell (i, j) covers [i, i+1) x [j, j+1) resolutions from the origin.
  const double c = std::cos(grid.origin_yaw), s = std::sin(grid.origin_yaw);
  auto toGrid = [&](const Point2& p) {
    const double dx = p.x - grid.origin.x, dy = p.y - grid.origin.y;
    return Point2{ c * dx + s * dy, -s * dx + c * dy };
  };
  auto toFrame = [&](const Point2& q) { return Point2{ grid.origin.x + c * q.x - s * q.y, grid.origin.y + s * q.x + c * q.y }; };
  const Point2 ga = toGrid(a), gb = toGrid(b);
  const double r = grid.resolution;
  const double extent_x = grid.width * r, extent_y = grid.height * r;
  SegmentCheck best;
  auto consider = [&](const Point2& g, const std::string& what) {
    const double along = alongSegment(g, ga, gb);
    if (best.clear || along < best.along)
      best = blocked(along, toFrame(g), what);
  };
  // The swept disc must lie inside the grid: outside it nothing is known.
  for (const Point2& end : { ga, gb })
  {
    if (end.x - clearance < 0.0 || end.y - clearance < 0.0 || end.x + clearance > extent_x ||
        end.y + clearance > extent_y)
      consider(end, "the edge of the map");
  }
  const double reach = clearance + 0.5 * std::sqrt(2.0) * r;
  const int i0 = std::max(0, static_cast<int>(std::floor((std::min(ga.x, gb.x) - reach) / r)));
  const int i1 = std::min(grid.width - 1, static_cast<int>(std::floor((std::max(ga.x, gb.x) + reach) / r)));
  const int j0 = std::max(0, static_cast<int>(std::floor((std::min(ga.y, gb.y) - reach) / r)));
  const int j1 = std::min(grid.height - 1, static_cast<int>(std::floor((std::max(ga.y, gb.y) + reach) / r)));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i)
    {
      const int v = grid.cells[static_cast<size_t>(j) * static_cast<size_t>(grid.width) + static_cast<size_t>(i)];
      const bool unknown = v < 0;
      if (!unknown && v < grid.occupied_threshold)
        continue;
      const Point2 centre{ (i + 0.5) * r, (j + 0.5) * r };
      if (pointSegmentDistance(centre, ga, gb) <= reach)
        consider(centre, unknown ? "an unknown cell of the map" : "an occupied cell of the map");
    }
  return best;
}

SegmentCheck checkSegment(const Point2& a, const Point2& b, const FreeSpaceView& view)
{
  if (!view.scan_points)
    return blocked(0.0, a, "no usable scan");
  SegmentCheck result = checkSegmentAgainstPoints(a, b, *view.scan_points, view.clearance);
  if (view.grid)
  {
    const SegmentCheck g = checkSegmentAgainstGrid(a, b, *view.grid, view.clearance);
    if (!g.clear && (result.clear || g.along < result.along))
      result = g;
  }
  else
  {
    // Without a map only the lidar vouches for the floor, and only as far as it reaches.
    const double far = std::max(std::hypot(a.x - view.scan_origin.x, a.y - view.scan_origin.y),
                                std::hypot(b.x - view.scan_origin.x, b.y - view.scan_origin.y));
    if (far + view.clearance > view.scan_range)
    {
      const double along = std::max(0.0, view.scan_range - view.clearance -
                                               std::hypot(a.x - view.scan_origin.x, a.y - view.scan_origin.y));
      if (result.clear || along < result.along)
        result = blocked(along, b, "beyond the lidar's range");
    }
  }
  return result;
}

GraphEntry nearestReachableNode(const TopoMap& map, const Point2& robot, const FreeSpaceView& view, size_t max_tries)
{
  GraphEntry entry;
  std::vector<std::pair<double, int>> by_distance;
  by_distance.reserve(static_cast<size_t>(map.numNodes()));
  for (int s = 0; s < map.numNodes(); ++s)
    by_distance.emplace_back(std::hypot(map.node(s).x - robot.x, map.node(s).y - robot.y), s);
  std::sort(by_distance.begin(), by_distance.end());
  if (by_distance.empty())
  {
    entry.message = "map " + printable(map.name()) + " has no node";
    return entry;
  }
  entry.nearest = by_distance.front().second;
  entry.nearest_distance = by_distance.front().first;
  std::string refusals;
  const size_t tries = std::min(max_tries, by_distance.size());
  for (size_t k = 0; k < tries; ++k)
  {
    const auto [d, s] = by_distance[k];
    const TopoNode& n = map.node(s);
    const SegmentCheck check = checkSegment(robot, { n.x, n.y }, view);
    if (check.clear)
    {
      entry.node = s;
      entry.distance = d;
      entry.message = "off the graph (" + fixedDecimal(entry.nearest_distance, 2) + " m from the nearest node, " +
                      printable(map.node(entry.nearest).name) + "): first straight to " + printable(n.name) +
                      ", the nearest node reachable in a straight line, " + fixedDecimal(d, 2) + " m away";
      return entry;
    }
    if (k < 3)
      refusals += std::string(refusals.empty() ? "" : "; ") + printable(n.name) + " at " + fixedDecimal(d, 2) + " m: " +
                  check.describe();
  }
  entry.message = "the robot is off the graph, " + fixedDecimal(entry.nearest_distance, 2) + " m from the nearest node " +
                  printable(map.node(entry.nearest).name) + ", and no node (of the " + std::to_string(tries) +
                  " nearest) can be reached in a straight line: " + refusals;
  return entry;
}
}  // namespace lifelong_nav
