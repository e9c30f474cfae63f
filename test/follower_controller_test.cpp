// The follower's control law, closed around the Bullet world (no ROS): it reaches the last point, turns
// corners, stops on an empty path, lets a new path replace the old one and reports a blocked robot; and the safety
// stop of path_follower_node (nearestAhead, rangeFrom) keeps it off a wall however slow its scans.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "lifelong_nav/sim/follower_controller.h"
#include "lifelong_nav/sim/world.h"

using namespace lifelong_nav::sim;

namespace
{
constexpr double kDt = 0.005;         // physics step, s
constexpr int kStepsPerControl = 10;  // 20 Hz control

std::string fixture(const std::string& name)
{
  return std::string(LN_SOURCE_DIR) + "/test/fixtures/worlds/" + name;
}

// Run the closed loop until the follower leaves Following or `seconds` pass; returns the final state.
FollowerState drive(World& world, FollowerController& follower, double seconds)
{
  const int n = static_cast<int>(seconds / kDt);
  for (int i = 0; i < n; ++i)
  {
    if (i % kStepsPerControl == 0)
    {
      const BodyVelocity v = follower.update(world.robot().pose, world.time());
      world.setCommand(v.linear, v.angular);
      if (follower.state() != FollowerState::Following)
        break;
    }
    world.step(kDt);
  }
  return follower.state();
}

double distanceTo(const World& world, const Pose2D& p)
{
  const Pose2D r = world.robot().pose;
  return std::hypot(r.x - p.x, r.y - p.y);
}
}  // namespace

TEST(FollowerController, ReachesTheEndOfAStraightPath)
{
  World world(loadWorldFile(fixture("open_field.yaml")));
  FollowerController follower;
  ASSERT_TRUE(follower.setPath({{0, 0, 0}, {1.0, 0, 0}, {2.0, 0, 0}}, world.time()));
  EXPECT_EQ(drive(world, follower, 30.0), FollowerState::Arrived);
  EXPECT_LT(distanceTo(world, {2.0, 0, 0}), follower.params().goal_tolerance);
  EXPECT_NEAR(follower.distanceRemaining(), 0.0, follower.params().goal_tolerance);
  EXPECT_EQ(follower.targetIndex(), 2u);
  EXPECT_LT(world.time(), 2.0 / 0.22 + 3.0);  // close to full speed most of the way
}

TEST(FollowerController, TurnsCornersInsideACorridor)
{
  // An L-shaped corridor 0.6 m wide: the follower must turn without touching its walls.
  WorldSpec spec;
  spec.walls = {{"", 0.7, 0.3, 2.0, 0.05, 0.0},
                {"", 1.0, -0.3, 2.6, 0.05, 0.0},
                {"", 1.7, 1.3, 2.0, 0.05, M_PI / 2},
                {"", 2.3, 1.0, 2.6, 0.05, M_PI / 2},
                {"", -0.3, 0.0, 0.6, 0.05, M_PI / 2}};
  World world(spec);
  FollowerController follower;
  follower.setPath({{0, 0, 0}, {2.0, 0, 0}, {2.0, 2.0, 0}}, world.time());
  EXPECT_EQ(drive(world, follower, 40.0), FollowerState::Arrived);
  EXPECT_LT(distanceTo(world, {2.0, 2.0, 0}), 0.05);
  EXPECT_EQ(world.contactCount(), 0u);
}

TEST(FollowerController, EmptyPathStopsAndNewPathReplacesTheOld)
{
  World world(loadWorldFile(fixture("open_field.yaml")));
  FollowerController follower;
  follower.setPath({{2.0, 0, 0}}, world.time());
  drive(world, follower, 2.0);
  EXPECT_EQ(follower.state(), FollowerState::Following);
  EXPECT_GT(world.robot().pose.x, 0.1);

  follower.setPath({}, world.time());
  EXPECT_EQ(follower.state(), FollowerState::Idle);
  const BodyVelocity v = follower.update(world.robot().pose, world.time());
  EXPECT_EQ(v.linear, 0.0);
  EXPECT_EQ(v.angular, 0.0);

  follower.setPath({{0.0, 1.0, 0}}, world.time());
  EXPECT_EQ(drive(world, follower, 30.0), FollowerState::Arrived);
  EXPECT_LT(distanceTo(world, {0.0, 1.0, 0}), 0.05);
}

TEST(FollowerController, ReportsBlockedWhenNoProgressIsMade)
{
  World world(loadWorldFile(fixture("wall_ahead.yaml")));  // wall face at x = 1.0
  FollowerParams params;
  params.blocked_timeout = 3.0;
  FollowerController follower(params);
  follower.setPath({{0, 0, 0}, {2.0, 0, 0}}, world.time());
  EXPECT_EQ(drive(world, follower, 30.0), FollowerState::Blocked);
  EXPECT_LT(world.time(), 1.0 / 0.22 + params.blocked_timeout + 2.0);
  const BodyVelocity v = follower.update(world.robot().pose, world.time());
  EXPECT_EQ(v.linear, 0.0);
  EXPECT_EQ(v.angular, 0.0);
  EXPECT_NE(follower.message().find("blocked"), std::string::npos);
}

TEST(FollowerController, TimeHeldWithoutAPoseIsNotTimeWithoutProgress)
{
  FollowerParams params;
  params.blocked_timeout = 3.0;
  FollowerController follower(params);
  follower.setPath({{0, 0, 0}, {2.0, 0, 0}}, 0.0);
  follower.update({0, 0, 0}, 0.0);
  follower.update({0.1, 0, 0}, 0.5);  // progress at 0.5 s
  for (double t = 0.6; t < 20.0; t += 0.05)
    follower.hold(t);  // no pose for 19.4 s: held still
  follower.update({0.1, 0, 0}, 20.0);
  EXPECT_EQ(follower.state(), FollowerState::Following) << follower.message();
  // Without progress after the hold, the timeout runs on from where it stood: 0.1 s of it was used before the
  // first hold (0.5 s to 0.6 s), so it fires 2.9 s after the hold ended.
  for (int i = 1; i <= 56; ++i)  // 20.05 s ... 22.8 s at 20 Hz
    follower.update({0.1, 0, 0}, 20.0 + 0.05 * i);
  EXPECT_EQ(follower.state(), FollowerState::Following) << follower.message();
  follower.update({0.1, 0, 0}, 23.0);
  EXPECT_EQ(follower.state(), FollowerState::Blocked) << follower.message();
}

TEST(FollowerController, AJumpOfTheClockIsNotTimeWithoutProgress)
{
  // A simulator restarted under a running follower continues the old clock from where it extrapolates it, here
  // 29.95 s later; the control loop did not run in between, so only max_control_gap (1 s) of it counts.
  FollowerParams params;
  params.blocked_timeout = 3.0;
  FollowerController follower(params);
  follower.setPath({{0, 0, 0}, {2.0, 0, 0}}, 0.0);
  follower.update({0, 0, 0}, 0.0);  // progress at 0 s
  follower.update({0, 0, 0}, 0.05);
  follower.update({0, 0, 0}, 30.0);
  EXPECT_EQ(follower.state(), FollowerState::Following) << follower.message();
  // 0.05 s + 1 s of the timeout used: it fires 1.95 s after the jump.
  for (int i = 1; i <= 38; ++i)  // 30.05 s ... 31.9 s
    follower.update({0, 0, 0}, 30.0 + 0.05 * i);
  EXPECT_EQ(follower.state(), FollowerState::Following) << follower.message();
  follower.update({0, 0, 0}, 32.0);
  EXPECT_EQ(follower.state(), FollowerState::Blocked) << follower.message();
  // Without the allowance the same jump blocks at once.
  params.max_control_gap = 100.0;
  FollowerController strict(params);
  strict.setPath({{0, 0, 0}, {2.0, 0, 0}}, 0.0);
  strict.update({0, 0, 0}, 0.0);
  strict.update({0, 0, 0}, 30.0);
  EXPECT_EQ(strict.state(), FollowerState::Blocked) << strict.message();
}

TEST(FollowerController, RefusesNonFinitePathsAndParameters)
{
  FollowerController follower;
  EXPECT_FALSE(follower.setPath({{NAN, 0, 0}}, 0.0));
  EXPECT_EQ(follower.state(), FollowerState::Idle);
  FollowerParams bad;
  bad.max_linear_speed = -1.0;
  EXPECT_THROW(FollowerController{bad}, lifelong_nav::ArgumentError);
  bad = FollowerParams();
  bad.max_control_gap = 0.0;
  EXPECT_THROW(FollowerController{bad}, lifelong_nav::ArgumentError);
  EXPECT_NEAR(wrapAngle(3.0 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-0.5), -0.5, 1e-12);
}

TEST(FollowerController, HugeFiniteCoordinatesCannotDefeatTheBlockedCheck)
{
  // A path whose length overflows a double although every point is finite: refused, not followed.
  FollowerController follower;
  EXPECT_FALSE(follower.setPath({{0, 0, 0}, {1e308, 0, 0}, {-1e308, 0, 0}}, 0.0));
  EXPECT_EQ(follower.state(), FollowerState::Idle);
  EXPECT_NE(follower.message().find("not finite"), std::string::npos) << follower.message();

  // A finite path, but the robot so far from it that the remaining distance is infinite: that never counts as
  // progress, so the follower reports Blocked after blocked_timeout (it used to follow forever).
  FollowerParams params;
  params.blocked_timeout = 3.0;
  FollowerController far(params);
  ASSERT_TRUE(far.setPath({{1.7e308, 0, 0}}, 0.0));
  double t = 0.0;
  for (; t < 60.0 && far.state() == FollowerState::Following; t += 0.05)
    far.update({-1.7e308, 0, 0}, t);
  EXPECT_EQ(far.state(), FollowerState::Blocked) << far.message();
  EXPECT_LT(t, params.blocked_timeout + 0.2);

  // Huge but representable lengths: progress of 5 cm cannot show at 1e200 m, so this one is Blocked too.
  FollowerController huge(params);
  ASSERT_TRUE(huge.setPath({{0, 0, 0}, {1e200, 0, 0}}, 0.0));
  for (t = 0.0; t < 60.0 && huge.state() == FollowerState::Following; t += 0.05)
  {
    const BodyVelocity v = huge.update({0.01 * t, 0, 0}, t);
    EXPECT_TRUE(std::isfinite(v.linear) && std::isfinite(v.angular));
  }
  EXPECT_EQ(huge.state(), FollowerState::Blocked) << huge.message();
}

TEST(ObstacleStop, NearestAheadKeepsToTheConeAndReadsTheSpecialRanges)
{
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  // Four beams a quarter turn apart from -pi: behind, right, ahead, left.
  const double q = M_PI / 2.0;
  EXPECT_EQ(nearestAhead({0.5f, 0.6f, 2.0f, 0.7f}, -M_PI, q, 0.6), 2.0);
  EXPECT_EQ(nearestAhead({0.5f, 0.6f, 2.0f, 0.7f}, -M_PI, q, q + 1e-9), 0.6f);  // right and left in the cone
  EXPECT_EQ(nearestAhead({0.5f, 0.6f, inf, 0.7f}, -M_PI, q, 0.6), inf);         // no return
  EXPECT_EQ(nearestAhead({0.5f, 0.6f, nan, 0.7f}, -M_PI, q, 0.6), inf);         // no reading
  EXPECT_EQ(nearestAhead({0.5f, 0.6f, -inf, 0.7f}, -M_PI, q, 0.6), 0.0);        // closer than range_min
  EXPECT_EQ(nearestAhead({3.0f, 1.0f}, 0.0, 2.0 * M_PI - 0.1, 0.2), 1.0);    // at -0.1 rad, wrapped
}

TEST(ObstacleStop, RangeFromCarriesAScanForwardAlongItsHeading)
{
  const Pose2D at{1.0, 2.0, M_PI / 2.0};
  EXPECT_NEAR(rangeFrom(1.5, at, {1.0, 2.4, M_PI / 2.0}), 1.1, 1e-12);  // 0.4 m towards it
  EXPECT_NEAR(rangeFrom(1.5, at, {1.3, 1.9, 0.0}), 1.6, 1e-12);          // sideways does not count; backing off does
  EXPECT_EQ(rangeFrom(std::numeric_limits<double>::infinity(), at, {9, 9, 0}), std::numeric_limits<double>::infinity());
}

namespace
{
// Drive at the wall of wall_ahead.yaml with the safety stop of path_follower_node and a scan every `scan_period`
// (s); returns the contacts made. `carry` carries each scan forward by odometry (rangeFrom), else it is taken as is.
uint32_t approachWithSlowScans(double scan_period, bool carry, double* final_range)
{
  World world(loadWorldFile(fixture("wall_ahead.yaml")));  // wall face at x = 1.0
  FollowerController follower;
  follower.setPath({{0, 0, 0}, {3.0, 0, 0}}, world.time());
  const double stop_distance = 0.27, cone = 0.6;  // config/path_follower.yaml
  const int beams = world.config().lidar.beams;
  std::vector<float> ranges;
  double range = std::numeric_limits<double>::infinity(), next_scan = 0.0;
  Pose2D at_scan;
  for (int i = 0; i < static_cast<int>(8.0 / kDt); ++i)
  {
    if (world.time() >= next_scan - 1e-9)
    {
      world.scan(ranges);
      range = nearestAhead(ranges, 0.0, 2.0 * M_PI / beams, cone);
      at_scan = world.robot().pose;
      next_scan += scan_period;
    }
    if (i % kStepsPerControl == 0)
    {
      const Pose2D robot = world.robot().pose;
      BodyVelocity v = follower.update(robot, world.time());
      if ((carry ? rangeFrom(range, at_scan, robot) : range) < stop_distance && v.linear > 0.0)
        v.linear = 0.0;
      world.setCommand(v.linear, v.angular);
    }
    world.step(kDt);
  }
  world.scan(ranges);
  *final_range = nearestAhead(ranges, 0.0, 2.0 * M_PI / beams, cone);
  return world.contactCount();
}
}  // namespace

TEST(ObstacleStop, AScanCarriedForwardStopsShortOfTheWallThoughTheScannerIsSlow)
{
  // 1.5 s between scans is 0.33 m of travel at 0.22 m/s, more than the 0.13 m between the stop distance and contact
  // (the scanner sits 0.137 m from the wall when the Burger's 0.105 m radius touches it).
  double range = 0.0;
  EXPECT_EQ(approachWithSlowScans(1.5, true, &range), 0u);
  EXPECT_LT(range, 0.27);
  EXPECT_GT(range, 0.22);  // stopped within a control step or two of the stop distance, not short of it
  // Taken at face value the same scans let the robot drive into the wall: what the carrying forward is for.
  EXPECT_GT(approachWithSlowScans(1.5, false, &range), 0u);
  // At the simulator's 5 Hz it stops in the same place.
  EXPECT_EQ(approachWithSlowScans(0.2, true, &range), 0u);
  EXPECT_GT(range, 0.22);
}
