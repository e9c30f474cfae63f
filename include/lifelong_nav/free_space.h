/// @file free_space.h
/// Is a straight drive collision-free? The planner's checks of a segment against what the lidar sees (obstacle
/// points) and against an occupancy grid (nav_msgs/OccupancyGrid conventions), ROS-free (docs/ros_api.md, "Off the
/// graph"). A segment is clear when every obstacle is farther than `clearance` metres from it (the footprint radius
/// plus a margin): the robot's disc swept along it touches nothing.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// Least distance from `p` to the segment a–b, m (to `a` when a == b).
double pointSegmentDistance(const Point2& p, const Point2& a, const Point2& b);

/// An occupancy grid as nav_msgs/OccupancyGrid carries it: row-major from the origin cell, values 0–100 (the
/// occupancy probability in percent) or -1 (unknown).
struct OccupancyGrid2D
{
  double resolution = 0.05;  ///< m per cell
  Point2 origin;             ///< m, the corner of cell (0, 0) in the checking frame
  double origin_yaw = 0.0;   ///< rad, the grid's rotation in the checking frame
  int width = 0;             ///< cells along the grid's x
  int height = 0;            ///< cells along the grid's y
  std::vector<int8_t> cells; ///< width × height
  int occupied_threshold = 65;  ///< a cell at or above this is occupied (map_server's occupied_thresh 0.65)

  /// Throws ArgumentError when the resolution is not finite and positive, the origin is not finite, a size is
  /// negative or the cells do not number width × height.
  void validate() const;
};

/// Why a segment is not clear (`clear` false), or that it is.
struct SegmentCheck
{
  bool clear = true;
  double along = std::numeric_limits<double>::infinity();  ///< m from the segment's start to the nearest blocker
  Point2 at;            ///< the blocker: an obstacle point, or the centre of a cell
  std::string what;     ///< "an obstacle seen by the lidar", "an occupied cell of the map", "an unknown cell of the
                        ///< map", "the edge of the map", "beyond the lidar's range"

  /// "blocked 0.42 m along it by an occupied cell of the map at (5.60, -0.85)", or "clear".
  std::string describe() const;
};

/// The segment a–b against obstacle points (same frame): blocked by the point within `clearance` of it that is
/// nearest to `a` along the segment.
SegmentCheck checkSegmentAgainstPoints(const Point2& a, const Point2& b, const std::vector<Point2>& points,
                                       double clearance);

/// The segment a–b against a grid (a, b in the grid's checking frame): blocked by any occupied or unknown cell whose
/// square comes within `clearance` of it (tested conservatively: the cell's centre within clearance + half the
/// cell's diagonal), and by leaving the grid (outside it nothing is known). The grid must be valid.
SegmentCheck checkSegmentAgainstGrid(const Point2& a, const Point2& b, const OccupancyGrid2D& grid, double clearance);

/// What the planner knows of the free space around the robot for one decision, every part in the map frame.
struct FreeSpaceView
{
  const std::vector<Point2>* scan_points = nullptr;  ///< the latest fresh scan's returns; null: no usable scan
  Point2 scan_origin;          ///< where the scanner was
  double scan_range = 0.0;     ///< m, the scan's range_max: without a grid, a segment must end within it
  const OccupancyGrid2D* grid = nullptr;  ///< the map's occupancy grid; null: none published
  double clearance = 0.155;    ///< m, footprint radius + margin
};

/// A straight drive from a to b, checked on the scan (required: with none, nothing is known) and on the grid when
/// there is one. Without a grid, a segment that leaves the scan's range is not known to be clear.
SegmentCheck checkSegment(const Point2& a, const Point2& b, const FreeSpaceView& view);

/// How a robot that is off the graph (farther than the node tolerance from every node) gets onto it.
struct GraphEntry
{
  int node = -1;          ///< the nearest node reachable in a straight line; -1: none
  double distance = 0.0;  ///< m from the robot to it
  int nearest = -1;       ///< the nearest node at all
  double nearest_distance = 0.0;
  std::string message;    ///< what was decided, naming the node(s) and distances
};

/// The nearest node of `map` that a straight drive from `robot` reaches collision-free (checkSegment), trying the
/// nodes by distance, at most `max_tries` of them. With none, `node` is -1 and the message says how far the robot is
/// from which node and what blocks the nearest ones.
GraphEntry nearestReachableNode(const TopoMap& map, const Point2& robot, const FreeSpaceView& view,
                                size_t max_tries = 32);
}  // namespace lifelong_nav
