// Straight drives checked against lidar points and an occupancy grid (free_space.h): the planner's way onto the
// graph for a robot that is off it, and the last straight drive of a pose goal.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/free_space.h"

using namespace lifelong_nav;

namespace
{
/// An empty 10 m x 10 m grid at 0.05 m from (-5, -5), with a wall of cells along x = `wall_x` for y in [y0, y1].
OccupancyGrid2D room(double wall_x = 1e9, double y0 = 0.0, double y1 = 0.0)
{
  OccupancyGrid2D g;
  g.resolution = 0.05;
  g.origin = { -5.0, -5.0 };
  g.width = g.height = 200;
  g.cells.assign(200 * 200, 0);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i)
    {
      const double x = g.origin.x + (i + 0.5) * g.resolution, y = g.origin.y + (j + 0.5) * g.resolution;
      if (std::fabs(x - wall_x) < 0.05 && y >= y0 && y <= y1)
        g.cells[static_cast<size_t>(j) * 200 + static_cast<size_t>(i)] = 100;
    }
  return g;
}

/// The points of a wall along x = `x` for y in [y0, y1], every 2 cm (what a lidar returns from it).
std::vector<Point2> wallPoints(double x, double y0, double y1)
{
  std::vector<Point2> pts;
  for (double y = y0; y <= y1 + 1e-9; y += 0.02)
    pts.push_back({ x, y });
  return pts;
}

TopoMap threeNodes()
{
  // Home at the origin, a waypoint 4 m east, a destination 4 m north of the waypoint.
  const std::string yaml = "name: three\nframe_id: map\nnodes:\n"
                           "  - {name: Home, kind: home, x: 0.0, y: 0.0}\n"
                           "  - {name: V1, kind: waypoint, x: 4.0, y: 0.0, parent: Home, branch: forward}\n"
                           "  - {name: D1, kind: destination, x: 4.0, y: 4.0, parent: V1, branch: left}\n";
  return TopoMap::fromYaml(yaml, "three.yaml");
}
}  // namespace

TEST(FreeSpace, PointSegmentDistanceClampsToTheEnds)
{
  EXPECT_DOUBLE_EQ(pointSegmentDistance({ 1.0, 1.0 }, { 0.0, 0.0 }, { 2.0, 0.0 }), 1.0);
  EXPECT_DOUBLE_EQ(pointSegmentDistance({ 3.0, 0.0 }, { 0.0, 0.0 }, { 2.0, 0.0 }), 1.0);
  EXPECT_DOUBLE_EQ(pointSegmentDistance({ -3.0, 4.0 }, { 0.0, 0.0 }, { 2.0, 0.0 }), 5.0);
  EXPECT_DOUBLE_EQ(pointSegmentDistance({ 3.0, 4.0 }, { 0.0, 0.0 }, { 0.0, 0.0 }), 5.0);  // a == b
}

TEST(FreeSpace, PointsWithinTheClearanceBlockTheNearestFirst)
{
  const Point2 a{ 0.0, 0.0 }, b{ 3.0, 0.0 };
  // A wall across the segment at x = 2 and another at x = 1: the one at 1 m blocks first.
  std::vector<Point2> pts = wallPoints(2.0, -1.0, 1.0);
  const std::vector<Point2> nearer = wallPoints(1.0, -1.0, 1.0);
  pts.insert(pts.end(), nearer.begin(), nearer.end());
  const SegmentCheck c = checkSegmentAgainstPoints(a, b, pts, 0.155);
  EXPECT_FALSE(c.clear);
  EXPECT_NEAR(c.along, 1.0, 1e-9);
  EXPECT_NEAR(c.at.x, 1.0, 1e-9);
  EXPECT_NE(c.describe().find("lidar"), std::string::npos) << c.describe();
  // A wall beside the segment, 0.2 m off it, leaves it clear at 0.155 m and blocks it at 0.25 m.
  const std::vector<Point2> beside = { { 1.0, 0.2 }, { 2.0, -0.2 } };
  EXPECT_TRUE(checkSegmentAgainstPoints(a, b, beside, 0.155).clear);
  EXPECT_FALSE(checkSegmentAgainstPoints(a, b, beside, 0.25).clear);
  // Past the end, within the clearance of it, counts: the robot's disc at the end touches it.
  EXPECT_FALSE(checkSegmentAgainstPoints(a, b, { { 3.1, 0.0 } }, 0.155).clear);
  EXPECT_TRUE(checkSegmentAgainstPoints(a, b, { { 3.2, 0.0 } }, 0.155).clear);
  // Non-finite points are not obstacles.
  EXPECT_TRUE(checkSegmentAgainstPoints(a, b, { { NAN, 0.0 }, { INFINITY, 0.0 } }, 0.155).clear);
}

TEST(FreeSpace, OccupiedUnknownAndOffGridCellsBlock)
{
  const OccupancyGrid2D open = room();
  EXPECT_TRUE(checkSegmentAgainstGrid({ -2.0, -2.0 }, { 3.0, 2.5 }, open, 0.155).clear);
  const OccupancyGrid2D wall = room(1.5, -1.0, 1.0);
  const SegmentCheck c = checkSegmentAgainstGrid({ 0.0, 0.0 }, { 3.0, 0.0 }, wall, 0.155);
  EXPECT_FALSE(c.clear);
  EXPECT_NEAR(c.along, 1.475, 1e-9) << c.describe();  // the projection of the first wall cell's centre
  EXPECT_NE(c.what.find("occupied"), std::string::npos);
  // Around the end of the wall (it ends at y = 1): clear at y = 1.5, blocked at y = 1.1.
  EXPECT_TRUE(checkSegmentAgainstGrid({ 0.0, 1.5 }, { 3.0, 1.5 }, wall, 0.155).clear);
  EXPECT_FALSE(checkSegmentAgainstGrid({ 0.0, 1.1 }, { 3.0, 1.1 }, wall, 0.155).clear);
  // Unknown (-1) blocks: nothing is known there.
  OccupancyGrid2D unknown = open;
  unknown.cells[static_cast<size_t>(100) * 200 + 120] = -1;  // the cell around (1.025, 0.025)
  const SegmentCheck u = checkSegmentAgainstGrid({ 0.0, 0.0 }, { 3.0, 0.0 }, unknown, 0.155);
  EXPECT_FALSE(u.clear);
  EXPECT_NE(u.what.find("unknown"), std::string::npos);
  // A segment that leaves the grid is not known to be clear.
  const SegmentCheck off = checkSegmentAgainstGrid({ 0.0, 0.0 }, { 6.0, 0.0 }, open, 0.155);
  EXPECT_FALSE(off.clear);
  EXPECT_NE(off.what.find("edge of the map"), std::string::npos);
  // Below the threshold a cell is free.
  OccupancyGrid2D faint = open;
  faint.cells[static_cast<size_t>(100) * 200 + 120] = 40;
  EXPECT_TRUE(checkSegmentAgainstGrid({ 0.0, 0.0 }, { 3.0, 0.0 }, faint, 0.155).clear);
}

TEST(FreeSpace, ARotatedGridIsReadInItsOwnAxes)
{
  // A grid turned a quarter turn: its x axis is the frame's y. Its column i = 130 (grid x 6.525 m from the
  // corner) lies along the frame's y = 1.525 m.
  OccupancyGrid2D g;
  g.resolution = 0.05;
  g.origin = { 5.0, -5.0 };  // the corner, then +90 degrees: the grid spans x in [-5, 5], y in [-5, 5]
  g.origin_yaw = M_PI / 2;
  g.width = g.height = 200;
  g.cells.assign(200 * 200, 0);
  for (int j = 0; j < 200; ++j)
    g.cells[static_cast<size_t>(j) * 200 + 130] = 100;  // grid x = 6.5 m from the corner: frame y = 1.5
  EXPECT_FALSE(checkSegmentAgainstGrid({ 0.0, 0.0 }, { 0.0, 3.0 }, g, 0.155).clear);
  EXPECT_TRUE(checkSegmentAgainstGrid({ -3.0, 0.0 }, { 3.0, 0.0 }, g, 0.155).clear);
}

TEST(FreeSpace, BadGridsAreRefused)
{
  OccupancyGrid2D g = room();
  g.cells.pop_back();
  EXPECT_THROW(g.validate(), ArgumentError);
  OccupancyGrid2D r = room();
  r.resolution = 0.0;
  EXPECT_THROW(r.validate(), ArgumentError);
  OccupancyGrid2D o = room();
  o.origin.x = NAN;
  EXPECT_THROW(o.validate(), ArgumentError);
  EXPECT_NO_THROW(room().validate());
}

TEST(FreeSpace, WithoutAScanNothingIsClearAndWithoutAMapOnlyTheLidarsRange)
{
  const std::vector<Point2> none;
  FreeSpaceView view;
  EXPECT_FALSE(checkSegment({ 0.0, 0.0 }, { 1.0, 0.0 }, view).clear);  // no scan
  view.scan_points = &none;
  view.scan_origin = { 0.0, 0.0 };
  view.scan_range = 3.5;
  EXPECT_TRUE(checkSegment({ 0.0, 0.0 }, { 3.0, 0.0 }, view).clear);
  const SegmentCheck far = checkSegment({ 0.0, 0.0 }, { 3.4, 0.0 }, view);  // 3.4 + clearance > 3.5
  EXPECT_FALSE(far.clear);
  EXPECT_NE(far.what.find("range"), std::string::npos);
  // With a map, the map vouches beyond the lidar's range.
  const OccupancyGrid2D open = room();
  view.grid = &open;
  EXPECT_TRUE(checkSegment({ 0.0, 0.0 }, { 4.5, 0.0 }, view).clear);
  // Both are read: a point the lidar sees blocks although the map is empty, and a wall of the map although the
  // lidar saw nothing.
  const std::vector<Point2> box = { { 2.0, 0.05 } };
  view.scan_points = &box;
  EXPECT_FALSE(checkSegment({ 0.0, 0.0 }, { 4.0, 0.0 }, view).clear);
  const OccupancyGrid2D wall = room(1.5, -1.0, 1.0);
  view.scan_points = &none;
  view.grid = &wall;
  EXPECT_FALSE(checkSegment({ 0.0, 0.0 }, { 3.0, 0.0 }, view).clear);
}

TEST(FreeSpace, NearestReachableNodeSkipsTheOnesBehindAWall)
{
  const TopoMap map = threeNodes();
  const OccupancyGrid2D wall = room(1.5, -1.0, 1.0);  // between Home's side and V1
  const std::vector<Point2> none;
  FreeSpaceView view;
  view.scan_points = &none;
  view.scan_range = 3.5;
  view.grid = &wall;
  // At (1.9, 0.3), east of the wall: Home (1.92 m) is nearer but behind it, V1 (2.12 m) is reachable.
  const Point2 robot{ 1.9, 0.3 };
  view.scan_origin = robot;
  const GraphEntry e = nearestReachableNode(map, robot, view);
  ASSERT_EQ(e.node, map.find("V1")) << e.message;
  EXPECT_NEAR(e.distance, std::hypot(2.1, 0.3), 1e-9);
  EXPECT_EQ(e.nearest, map.home());
  EXPECT_NE(e.message.find("V1"), std::string::npos) << e.message;
  // West of the wall, Home is the nearest and reachable.
  const GraphEntry w = nearestReachableNode(map, { 0.5, 0.5 }, view);
  EXPECT_EQ(w.node, map.home()) << w.message;
}

TEST(FreeSpace, NoNodeReachableNamesTheNearestAndHowFar)
{
  const TopoMap map = threeNodes();
  // A closed box of lidar points around the robot at (2, 2).
  std::vector<Point2> box;
  for (double t = -0.5; t <= 0.5; t += 0.02)
  {
    box.push_back({ 2.0 + t, 1.5 });
    box.push_back({ 2.0 + t, 2.5 });
    box.push_back({ 1.5, 2.0 + t });
    box.push_back({ 2.5, 2.0 + t });
  }
  const OccupancyGrid2D open = room();
  FreeSpaceView view;
  view.scan_points = &box;
  view.scan_origin = { 2.0, 2.0 };
  view.scan_range = 3.5;
  view.grid = &open;
  const GraphEntry e = nearestReachableNode(map, { 2.0, 2.0 }, view);
  EXPECT_EQ(e.node, -1);
  EXPECT_NEAR(e.nearest_distance, std::hypot(2.0, 2.0), 1e-9);
  EXPECT_NE(e.message.find("2.83 m from the nearest node"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("no node"), std::string::npos) << e.message;
}
