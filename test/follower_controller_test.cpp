// The follower's control law, closed around the Bullet world (no ROS): it reaches the last point, turns
// corners, stops on an empty path, lets a new path replace the old one and reports a blocked robot.
#include <gtest/gtest.h>

#include <cmath>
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
  follower.update({0.1, 0, 0}, 22.8);
  EXPECT_EQ(follower.state(), FollowerState::Following) << follower.message();
  follower.update({0.1, 0, 0}, 23.0);
  EXPECT_EQ(follower.state(), FollowerState::Blocked) << follower.message();
}

TEST(FollowerController, RefusesNonFinitePathsAndParameters)
{
  FollowerController follower;
  EXPECT_FALSE(follower.setPath({{NAN, 0, 0}}, 0.0));
  EXPECT_EQ(follower.state(), FollowerState::Idle);
  FollowerParams bad;
  bad.max_linear_speed = -1.0;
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
