// The Bullet world without ROS: odometry of a straight run and of a turn in place, a wall that
// stops the robot and counts one contact, lidar range to a known wall, and repeatability.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "lifelong_nav/sim/world.h"

using namespace lifelong_nav::sim;

namespace
{
constexpr double kDt = 0.005;  // 200 Hz physics, the node's default

std::string fixture(const std::string& name)
{
  return std::string(LN_SOURCE_DIR) + "/test/fixtures/worlds/" + name;
}

void run(World& world, double seconds)
{
  const int n = static_cast<int>(std::lround(seconds / kDt));
  for (int i = 0; i < n; ++i)
    world.step(kDt);
}

BoxSpec box(const std::string& name, double x, double y, double sx, double sy, double yaw = 0.0)
{
  BoxSpec b;
  b.name = name;
  b.x = x;
  b.y = y;
  b.size_x = sx;
  b.size_y = sy;
  b.yaw = yaw;
  return b;
}
}  // namespace

TEST(World, FullSpeedForTenSecondsCoversTwoPointTwoMetres)
{
  World world(loadWorldFile(fixture("open_field.yaml")));
  EXPECT_EQ(world.setCommand(0.22, 0.0), CommandResult::Accepted);
  run(world, 10.0);
  const RobotState s = world.robot();
  EXPECT_NEAR(s.pose.x, 2.2, 0.02 * 2.2);
  EXPECT_NEAR(s.pose.y, 0.0, 1e-5);
  EXPECT_NEAR(s.pose.yaw, 0.0, 1e-5);
  EXPECT_NEAR(s.velocity.linear, 0.22, 1e-5);
  EXPECT_NEAR(world.time(), 10.0, 1e-9);
  EXPECT_EQ(world.contactCount(), 0u);
}

TEST(World, FullTurnInPlaceComesBackToTheStartHeading)
{
  World world(loadWorldFile(fixture("open_field.yaml")));
  const double omega = 1.0;
  const double alpha = world.config().robot.drive.max_angular_acceleration;
  world.setCommand(0.0, omega);
  // Ramping up to ω at α loses ω²/(2α) rad against the ideal; run exactly long enough for one turn.
  const double duration = 2.0 * M_PI / omega + omega / (2.0 * alpha);
  double turned = 0.0;
  double previous = world.robot().pose.yaw;
  const int n = static_cast<int>(std::lround(duration / kDt));
  for (int i = 0; i < n; ++i)
  {
    world.step(kDt);
    const double yaw = world.robot().pose.yaw;
    turned += std::remainder(yaw - previous, 2.0 * M_PI);
    previous = yaw;
  }
  EXPECT_NEAR(turned, 2.0 * M_PI, 0.01 * 2.0 * M_PI);
  EXPECT_NEAR(std::remainder(world.robot().pose.yaw, 2.0 * M_PI), 0.0, 0.05);
  EXPECT_NEAR(world.robot().pose.x, 0.0, 1e-3);
  EXPECT_NEAR(world.robot().pose.y, 0.0, 1e-3);
  EXPECT_NEAR(world.robot().velocity.angular, omega, 1e-5);
}

TEST(World, CommandsAreClampedAndNonFiniteOnesDropped)
{
  World world(loadWorldFile(fixture("open_field.yaml")));
  EXPECT_EQ(world.setCommand(5.0, -10.0), CommandResult::Clamped);
  EXPECT_DOUBLE_EQ(world.command().linear, 0.22);
  EXPECT_DOUBLE_EQ(world.command().angular, -2.84);
  EXPECT_EQ(world.setCommand(std::nan(""), 0.0), CommandResult::Rejected);
  EXPECT_EQ(world.setCommand(0.1, INFINITY), CommandResult::Rejected);
  EXPECT_DOUBLE_EQ(world.command().linear, 0.22);  // the last good command stays
  run(world, 1.0);
  EXPECT_TRUE(std::isfinite(world.robot().pose.x));
  EXPECT_THROW(world.step(0.0), lifelong_nav::ArgumentError);
  EXPECT_THROW(world.step(std::nan("")), lifelong_nav::ArgumentError);
}

TEST(World, AccelerationIsLimited)
{
  World world(loadWorldFile(fixture("open_field.yaml")));
  const double a = world.config().robot.drive.max_linear_acceleration;
  world.setCommand(0.22, 0.0);
  world.step(kDt);
  EXPECT_NEAR(world.driveVelocity().linear, a * kDt, 1e-5);
}

TEST(World, AWallStopsTheRobotAndCountsOneContact)
{
  World world(loadWorldFile(fixture("wall_ahead.yaml")));  // near face at x = 1.0
  world.setCommand(0.22, 0.0);
  run(world, 10.0);  // would be 2.2 m without the wall
  const RobotState s = world.robot();
  EXPECT_NEAR(s.pose.x, 1.0 - world.config().robot.radius, 0.01);
  EXPECT_NEAR(s.velocity.linear, 0.0, 0.01);
  EXPECT_TRUE(world.inContact());
  EXPECT_EQ(world.contactCount(), 1u);

  // Backing off ends the contact; driving in again begins a second one.
  world.setCommand(-0.2, 0.0);
  run(world, 1.0);
  EXPECT_FALSE(world.inContact());
  EXPECT_EQ(world.contactCount(), 1u);
  world.setCommand(0.2, 0.0);
  run(world, 3.0);
  EXPECT_EQ(world.contactCount(), 2u);
}

TEST(World, SlidingAlongAWallIsOneContact)
{
  World world(loadWorldFile(fixture("wall_ahead.yaml")));  // near face at x = 1.0, 3 m long
  world.resetRobot({0.0, -1.0, M_PI / 6.0});              // 30° into the wall
  world.setCommand(0.22, 0.0);
  run(world, 12.0);
  EXPECT_EQ(world.contactCount(), 1u);
  EXPECT_TRUE(world.inContact());
  const RobotState s = world.robot();
  EXPECT_NEAR(s.pose.x, 1.0 - world.config().robot.radius, 0.01);  // pressed against the face...
  EXPECT_GT(s.pose.y, 0.0);                                         // ...having slid along it
  EXPECT_NEAR(s.pose.yaw, M_PI / 6.0, 0.01);                        // without being spun round
}

TEST(World, LidarMeasuresTheDistanceToAKnownWall)
{
  World world(loadWorldFile(fixture("wall_ahead.yaml")));  // near face at x = 1.0
  const LidarConfig& lidar = world.config().lidar;
  std::vector<float> ranges;
  world.scan(ranges);
  ASSERT_EQ(ranges.size(), 360u);
  EXPECT_NEAR(ranges[0], 1.0 - lidar.x, 0.01);
  // 30° to the left the beam meets the same wall obliquely.
  EXPECT_NEAR(ranges[30], (1.0 - lidar.x) / std::cos(M_PI / 6.0), 0.01);
  // Nothing behind within range: +inf (REP 117), and the robot never sees itself.
  EXPECT_TRUE(std::isinf(ranges[180]) && ranges[180] > 0);
  for (float r : ranges)
    EXPECT_TRUE(std::isinf(r) || r >= lidar.range_min);

  // A box turned 45° presents its corner: 2 m ahead minus half its diagonal.
  world.resetRobot({-1.0, 1.2, 0.0});
  world.addObstacle(box("diamond", 1.0 - 0.3, 1.2, 0.4, 0.4, M_PI / 4.0));
  world.scan(ranges);
  EXPECT_NEAR(ranges[0], 1.7 - 0.2 * std::sqrt(2.0) - lidar.x, 0.01);
  world.removeObstacle("diamond");

  // Turned to face +y the wall is to the right (beam 270).
  world.resetRobot({0.0, 0.0, M_PI / 2.0});
  world.scan(ranges);
  EXPECT_NEAR(ranges[270], 1.0 - lidar.y, 0.01 + std::fabs(lidar.x));
  EXPECT_TRUE(std::isinf(ranges[0]));
}

TEST(World, ObstaclesCanBeAddedAndRemovedAtRunTime)
{
  World world(loadWorldFile(fixture("open_field.yaml")));
  std::vector<float> ranges;
  world.scan(ranges);
  EXPECT_TRUE(std::isinf(ranges[0]));
  EXPECT_FALSE(world.addObstacle(box("cuboid", 1.0, 0.0, 0.4, 0.4)));
  world.scan(ranges);
  EXPECT_NEAR(ranges[0], 0.8 - world.config().lidar.x, 0.01);
  EXPECT_TRUE(world.addObstacle(box("cuboid", 2.0, 0.0, 0.4, 0.4)));  // replaces it
  world.scan(ranges);
  EXPECT_NEAR(ranges[0], 1.8 - world.config().lidar.x, 0.01);
  EXPECT_THROW(world.addObstacle(box("on_robot", 0.0, 0.0, 0.4, 0.4)), lifelong_nav::WorldError);
  EXPECT_THROW(world.addObstacle(box("bad name", 3.0, 0.0, 0.4, 0.4)), lifelong_nav::WorldError);
  EXPECT_EQ(world.obstacleNames(), std::vector<std::string>{"cuboid"});

  world.setCommand(0.22, 0.0);
  run(world, 10.0);
  EXPECT_EQ(world.contactCount(), 1u);
  EXPECT_NEAR(world.robot().pose.x, 1.8 - world.config().robot.radius, 0.01);
  EXPECT_TRUE(world.removeObstacle("cuboid"));
  EXPECT_FALSE(world.removeObstacle("cuboid"));
  run(world, 1.0);
  EXPECT_GT(world.robot().pose.x, 1.8);
  world.scan(ranges);
  EXPECT_TRUE(std::isinf(ranges[0]));
}

TEST(World, ResetPoseTeleportsAndRefusesWalls)
{
  World world(loadWorldFile(fixture("wall_ahead.yaml")));
  world.setCommand(0.2, 0.5);
  run(world, 1.0);
  world.resetRobot({-1.0, -1.0, 1.0});
  EXPECT_NEAR(world.robot().pose.x, -1.0, 1e-5);
  EXPECT_NEAR(world.robot().pose.y, -1.0, 1e-5);
  EXPECT_NEAR(world.robot().pose.yaw, 1.0, 1e-5);
  EXPECT_DOUBLE_EQ(world.command().linear, 0.0);
  EXPECT_THROW(world.resetRobot({1.05, 0.0, 0.0}), lifelong_nav::WorldError);
  EXPECT_NEAR(world.robot().pose.x, -1.0, 1e-5);
  EXPECT_THROW(world.resetRobot({NAN, 0.0, 0.0}), lifelong_nav::WorldError);
}

TEST(World, SameSeedSameTrajectory)
{
  WorldConfig config;
  config.robot.wheel_noise = 0.05;
  config.lidar.noise_stddev = 0.01;
  config.seed = 42;
  const WorldSpec spec = loadWorldFile(fixture("wall_ahead.yaml"));
  World a(spec, config), b(spec, config);
  config.seed = 43;
  World c(spec, config);
  std::vector<float> scan_a, scan_b;
  bool c_differs = false;
  for (int i = 0; i < 4000; ++i)  // 20 s: curves, hits the wall, backs off
  {
    const double t = i * kDt;
    const double v = t < 12.0 ? 0.2 : -0.1;
    const double w = 0.3 * std::sin(t);
    a.setCommand(v, w);
    b.setCommand(v, w);
    c.setCommand(v, w);
    a.step(kDt);
    b.step(kDt);
    c.step(kDt);
    const Pose2D pa = a.robot().pose, pb = b.robot().pose, pc = c.robot().pose;
    ASSERT_EQ(pa.x, pb.x) << "step " << i;
    ASSERT_EQ(pa.y, pb.y) << "step " << i;
    ASSERT_EQ(pa.yaw, pb.yaw) << "step " << i;
    c_differs = c_differs || pa.x != pc.x || pa.y != pc.y;
    if (i % 40 == 0)
    {
      a.scan(scan_a);
      b.scan(scan_b);
      ASSERT_EQ(scan_a, scan_b) << "step " << i;
    }
  }
  EXPECT_EQ(a.contactCount(), b.contactCount());
  EXPECT_GE(a.contactCount(), 1u);
  EXPECT_TRUE(c_differs) << "a different seed should give a different noisy trajectory";
}

namespace
{
// A 4 m x 4 m room (inner faces at x, y = +-2) whose every side is 20 segments of 0.2 m, plus a field of
// 600 small posts outside it: a world with as many walls as a SLAM-grid world, where every hit and
// every contact is known from the geometry.
constexpr double kRoom = 2.0, kSegment = 0.2, kThick = 0.1;

WorldSpec segmentedRoom()
{
  WorldSpec spec;
  const int n = static_cast<int>(std::lround(2.0 * kRoom / kSegment));
  for (int i = 0; i < n; ++i)
  {
    const double c = -kRoom + (i + 0.5) * kSegment;
    spec.walls.push_back(box("", kRoom + 0.5 * kThick, c, kThick, kSegment));
    spec.walls.push_back(box("", -kRoom - 0.5 * kThick, c, kThick, kSegment));
    spec.walls.push_back(box("", c, kRoom + 0.5 * kThick, kSegment, kThick));
    spec.walls.push_back(box("", c, -kRoom - 0.5 * kThick, kSegment, kThick));
  }
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 20; ++j)
      spec.walls.push_back(box("", 4.0 + 0.5 * i, -5.0 + 0.5 * j, 0.1, 0.1, 0.1 * j));
  return spec;
}

// Index of the room segment along one side that holds coordinate v.
int segmentOf(double v)
{
  return static_cast<int>(std::floor((v + kRoom) / kSegment));
}
}  // namespace

TEST(World, ManyWallsGiveTheRangesOfTheRoomTheyForm)
{
  World world(segmentedRoom());
  const LidarConfig& lidar = world.config().lidar;
  for (const Pose2D& p : {Pose2D{0.0, 0.0, 0.0}, Pose2D{0.31, -0.47, 0.4}, Pose2D{-1.2, 0.9, -2.5}})
  {
    world.resetRobot(p);
    std::vector<float> ranges;
    world.scan(ranges);
    ASSERT_EQ(ranges.size(), 360u);
    const double fx = p.x + std::cos(p.yaw) * lidar.x - std::sin(p.yaw) * lidar.y;
    const double fy = p.y + std::sin(p.yaw) * lidar.x + std::cos(p.yaw) * lidar.y;
    for (int i = 0; i < 360; ++i)
    {
      const double a = p.yaw + i * 2.0 * M_PI / 360.0, dx = std::cos(a), dy = std::sin(a);
      double t = std::numeric_limits<double>::infinity();
      if (std::fabs(dx) > 1e-12)
        t = std::min(t, ((dx > 0 ? kRoom : -kRoom) - fx) / dx);
      if (std::fabs(dy) > 1e-12)
        t = std::min(t, ((dy > 0 ? kRoom : -kRoom) - fy) / dy);
      if (t > lidar.range_max)
        EXPECT_TRUE(std::isinf(ranges[i]) && ranges[i] > 0) << "beam " << i;
      else
        EXPECT_NEAR(ranges[i], t, 1e-4) << "beam " << i << " from (" << p.x << ", " << p.y << ")";
    }
  }
}

TEST(World, ContactsAreCountedPerWallAmongManyWalls)
{
  World world(segmentedRoom());
  const double r = world.config().robot.radius;
  // Straight into the middle of one segment: one contact, held while pressed.
  world.resetRobot({1.0, 0.1, 0.0});
  world.setCommand(0.22, 0.0);
  run(world, 8.0);
  EXPECT_NEAR(world.robot().pose.x, kRoom - r, 0.01);
  EXPECT_TRUE(world.inContact());
  EXPECT_EQ(world.contactCount(), 1u);
  // Easing off by two millimetres (inside the contact hysteresis) and pressing again is the same contact.
  world.setCommand(-0.01, 0.0);
  run(world, 0.3);
  world.stop();
  run(world, 0.1);
  const double gap = kRoom - r - world.robot().pose.x;
  EXPECT_GT(gap, world.config().contact.begin_distance);
  EXPECT_LT(gap, 0.003);
  EXPECT_TRUE(world.inContact());
  world.setCommand(0.05, 0.0);
  run(world, 1.0);
  EXPECT_EQ(world.contactCount(), 1u);
  // Backing off ends it.
  world.setCommand(-0.2, 0.0);
  run(world, 1.0);
  EXPECT_FALSE(world.inContact());
  // Straight into the seam between two segments: the robot touches both, two contacts begin.
  world.resetRobot({1.0, 0.2, 0.0});
  world.setCommand(0.22, 0.0);
  run(world, 8.0);
  EXPECT_TRUE(world.inContact());
  EXPECT_EQ(world.contactCount(), 3u);

  // Sliding along the wall at 30°: one contact per segment the contact point passes.
  world.resetRobot({1.0, -1.6, M_PI / 6.0});
  const uint32_t before = world.contactCount();
  world.setCommand(0.22, 0.0);
  double first_y = std::nan("");
  for (int i = 0; i < static_cast<int>(std::lround(16.0 / kDt)); ++i)
  {
    world.step(kDt);
    if (std::isnan(first_y) && world.inContact())
      first_y = world.robot().pose.y;
  }
  ASSERT_FALSE(std::isnan(first_y));
  const double last_y = world.robot().pose.y;
  EXPECT_NEAR(world.robot().pose.x, kRoom - r, 0.01);
  EXPECT_GT(last_y - first_y, 1.0);  // it slid past several seams
  EXPECT_EQ(world.contactCount() - before, static_cast<uint32_t>(segmentOf(last_y) - segmentOf(first_y) + 1));
}
