// The follower's control law, closed around the Bullet world (no ROS): it reaches the last point, turns
// corners, stops on an empty path, lets a new path replace the old one and reports a blocked robot; and the safety
// stop of path_follower_node reads the lidar as drivers publish it (no-return readings, the scanner's mount, a silent
// or stale lidar), keeps each scan in the odom frame so that it stays off a wall however slow its scans, and refuses
// limits it cannot hold.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "lifelong_nav/exceptions.h"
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

TEST(FollowerController, AFinalHeadingIsTurnedToOnTheSpotAtTheEnd)
{
  // Along +x to (2, 0), then a turn to face -y (yaw -pi/2): a repeated last pose with its yaw.
  World world(loadWorldFile(fixture("open_field.yaml")));
  FollowerController follower;
  ASSERT_TRUE(follower.setPath({{0, 0, 0}, {2.0, 0, 0}, {2.0, 0, -M_PI / 2}}, world.time(), true));
  EXPECT_EQ(drive(world, follower, 30.0), FollowerState::Arrived);
  for (int i = 0; i < 400; ++i)  // 2 s with the stop commanded: the base brakes within its limits and comes to rest
    world.step(kDt);
  const Pose2D end = world.robot().pose;
  EXPECT_LT(distanceTo(world, {2.0, 0, 0}), follower.params().goal_tolerance + 0.01);  // turned on the spot
  EXPECT_LE(std::fabs(wrapAngle(end.yaw + M_PI / 2)), follower.params().yaw_tolerance + 0.02) << end.yaw;
  EXPECT_NE(follower.message().find("heading"), std::string::npos) << follower.message();
  // Without final_heading the same path ends facing the way it came.
  World plain(loadWorldFile(fixture("open_field.yaml")));
  FollowerController no_turn;
  ASSERT_TRUE(no_turn.setPath({{0, 0, 0}, {2.0, 0, 0}, {2.0, 0, -M_PI / 2}}, plain.time()));
  EXPECT_EQ(drive(plain, no_turn, 30.0), FollowerState::Arrived);
  EXPECT_LT(std::fabs(wrapAngle(plain.robot().pose.yaw)), 0.3);
  // A non-finite final heading is refused.
  FollowerController bad;
  EXPECT_FALSE(bad.setPath({{0, 0, 0}, {1.0, 0, NAN}}, 0.0, true));
}

TEST(FollowerController, AFinalHeadingIsHeldWhenControlIsLateAndTheBaseCoasts)
{
  // Under lockstep, and on a busy machine, control steps come late (0.05-0.12 s of sim time apart in rostests) and
  // the pose tf gives a step can be a few steps old, which path_follower_node moves on by the command it holds
  // (advancePose); a base stopped from a turn decelerates within its limits. The robot must still come to rest
  // within yaw_tolerance of the final heading after a half turn.
  for (const int period : { kStepsPerControl, 24 })  // 0.05 s, 0.12 s
    for (const double lag : { 0.0, 0.06, 0.2 })
    {
      World world(loadWorldFile(fixture("open_field.yaml")));
      FollowerController follower;
      ASSERT_TRUE(follower.setPath({ { 0, 0, 0 }, { 1.0, 0, 0 }, { 1.0, 0, M_PI } }, world.time(), true));
      const size_t late = static_cast<size_t>(std::lround(lag / kDt));
      std::vector<Pose2D> seen;  // the poses of the last steps, the oldest first
      BodyVelocity command;
      for (int i = 0; i < static_cast<int>(30.0 / kDt); ++i)
      {
        seen.push_back(world.robot().pose);
        if (seen.size() > late + 1)
          seen.erase(seen.begin());
        if (i % period == 0 && follower.state() == FollowerState::Following)
        {
          command = follower.update(advancePose(seen.front(), command, lag), world.time());
          world.setCommand(command.linear, command.angular);
        }
        world.step(kDt);
      }
      EXPECT_EQ(follower.state(), FollowerState::Arrived) << follower.message();
      const double off = std::fabs(wrapAngle(world.robot().pose.yaw - M_PI));
      // Within the tolerance plus what the base turns while it brakes from the last slow step (0.02, as above).
      EXPECT_LE(off, follower.params().yaw_tolerance + 0.02)
          << "at rest " << off << " rad off the final heading; control every " << period * kDt << " s, the pose "
          << lag << " s late";
    }
}

TEST(FollowerController, AdvancePoseFollowsTheArcOfACommand)
{
  const Pose2D straight = advancePose({ 1.0, 2.0, M_PI / 2 }, { 0.2, 0.0 }, 0.5);
  EXPECT_NEAR(straight.x, 1.0, 1e-12);
  EXPECT_NEAR(straight.y, 2.1, 1e-12);
  EXPECT_NEAR(straight.yaw, M_PI / 2, 1e-12);
  const Pose2D spin = advancePose({ 0.0, 0.0, 3.0 }, { 0.0, 1.0 }, 0.5);  // on the spot, across ±π
  EXPECT_NEAR(spin.x, 0.0, 1e-12);
  EXPECT_NEAR(spin.y, 0.0, 1e-12);
  EXPECT_NEAR(spin.yaw, 3.5 - 2 * M_PI, 1e-12);
  // A quarter circle of radius 1 to the left from the origin facing +x ends at (1, 1) facing +y.
  const Pose2D arc = advancePose({ 0.0, 0.0, 0.0 }, { M_PI / 2, M_PI / 2 }, 1.0);
  EXPECT_NEAR(arc.x, 1.0, 1e-12);
  EXPECT_NEAR(arc.y, 1.0, 1e-12);
  EXPECT_NEAR(arc.yaw, M_PI / 2, 1e-12);
  EXPECT_EQ(advancePose({ 0.5, 0.5, 0.1 }, { 0.2, 0.3 }, 0.0).x, 0.5);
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

namespace
{
const float kInf = std::numeric_limits<float>::infinity();
const float kNan = std::numeric_limits<float>::quiet_NaN();

LaserScanReadings lds01(std::vector<float> ranges)
{
  LaserScanReadings s;
  s.angle_increment = 2.0 * M_PI / static_cast<double>(ranges.size());
  s.range_min = 0.12;  // the LDS-01's
  s.range_max = 3.5;
  s.ranges = std::move(ranges);
  return s;
}

// The scan of `world`'s lidar as tb3_sim_node publishes it, from a scanner mounted `mount_beams` beams turned
// counter-clockwise (beam i of the turned scanner is beam i + mount_beams of one facing forward).
LaserScanReadings worldScan(World& world, int mount_beams = 0)
{
  std::vector<float> forward;
  world.scan(forward);
  const int n = static_cast<int>(forward.size());
  std::vector<float> turned(forward.size());
  for (int i = 0; i < n; ++i)
    turned[static_cast<size_t>(i)] = forward[static_cast<size_t>(((i + mount_beams) % n + n) % n)];
  LaserScanReadings s = lds01(turned);
  s.range_min = world.config().lidar.range_min;
  s.range_max = world.config().lidar.range_max;
  return s;
}

Pose2D mountOf(const World& world, int mount_beams = 0)
{
  const LidarConfig& l = world.config().lidar;
  return {l.x, l.y, wrapAngle(2.0 * M_PI * mount_beams / l.beams)};
}
}  // namespace

TEST(LidarReading, RangesOutsideTheLimitsInfAndNanAreNoReturn)
{
  EXPECT_EQ(readRange(1.0f, 0.12, 3.5), RangeReading::Return);
  EXPECT_EQ(readRange(0.12f, 0.12, 3.5), RangeReading::Return);     // the limits themselves are returns
  EXPECT_EQ(readRange(3.5f, 0.12, 3.5), RangeReading::Return);
  EXPECT_EQ(readRange(0.0f, 0.12, 3.5), RangeReading::NoReturn);    // the LDS-01 driver's "no echo"
  EXPECT_EQ(readRange(0.05f, 0.12, 3.5), RangeReading::NoReturn);   // below range_min
  EXPECT_EQ(readRange(3.6f, 0.12, 3.5), RangeReading::NoReturn);    // beyond range_max
  EXPECT_EQ(readRange(kInf, 0.12, 3.5), RangeReading::NoReturn);
  EXPECT_EQ(readRange(kNan, 0.12, 3.5), RangeReading::NoReturn);
  EXPECT_EQ(readRange(-kInf, 0.12, 3.5), RangeReading::TooClose);   // REP 117: an object closer than range_min
}

TEST(LidarReading, ScanPointsKeepToTheReturnsAndNearestAheadToTheCone)
{
  // Four beams a quarter turn apart from -pi: behind, right, ahead, left; the scanner at the base's origin.
  LaserScanReadings s = lds01({0.5f, 0.6f, 2.0f, 0.7f});
  s.angle_min = -M_PI;
  const Pose2D origin;
  EXPECT_NEAR(nearestAhead(scanPoints(s, origin), origin, 0.6), 2.0, 1e-9);
  EXPECT_NEAR(nearestAhead(scanPoints(s, origin), origin, M_PI / 2 + 1e-9), 0.6, 1e-6);  // right and left in it
  s.ranges = {0.5f, 0.6f, 0.0f, 0.7f};  // no return ahead: clear
  EXPECT_EQ(nearestAhead(scanPoints(s, origin), origin, 0.6), std::numeric_limits<double>::infinity());
  s.ranges = {0.5f, 0.6f, kNan, 0.7f};
  EXPECT_EQ(nearestAhead(scanPoints(s, origin), origin, 0.6), std::numeric_limits<double>::infinity());
  s.ranges = {0.5f, 0.6f, 9.0f, 0.7f};  // beyond range_max
  EXPECT_EQ(nearestAhead(scanPoints(s, origin), origin, 0.6), std::numeric_limits<double>::infinity());
  s.ranges = {0.5f, 0.6f, -kInf, 0.7f};  // too close: at the scanner
  EXPECT_EQ(nearestAhead(scanPoints(s, origin), origin, 0.6), 0.0);
  s.ranges = {kInf, kInf, kInf, kInf};
  EXPECT_TRUE(scanPoints(s, origin).empty());
  s.angle_min = std::nan("");
  EXPECT_THROW(scanPoints(s, origin), lifelong_nav::ArgumentError);
}

TEST(LidarReading, TheScannersMountPlacesItsBeams)
{
  // A scanner 0.1 m behind the base's origin and turned to face backwards: its beam at +pi looks ahead of the base.
  LaserScanReadings s = lds01({0.5f, kInf, 1.0f, kInf});  // beams at 0, pi/2, pi, 3pi/2 of the scanner
  const Pose2D base;
  const Pose2D backwards{-0.1, 0.0, M_PI};
  const auto points = scanPoints(s, backwards);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_NEAR(points[0].x, -0.6, 1e-9);  // 0.5 m along the scanner's +x is behind the base
  EXPECT_NEAR(points[1].x, 0.9, 1e-6);   // 1.0 m along its -x is 0.9 m ahead of the base's origin
  EXPECT_NEAR(nearestAhead(points, base, 0.6), 0.9, 1e-6);
  // Taken as facing forward at the origin, the same scan would put the wall behind at 0.5 m ahead.
  EXPECT_NEAR(nearestAhead(scanPoints(s, Pose2D()), base, 0.6), 0.5, 1e-6);
}

TEST(LidarReading, ARotatedScannerSeesTheSameWorldOnceItsMountIsKnown)
{
  World world(loadWorldFile(fixture("wall_ahead.yaml")));  // wall face at x = 1.0
  const int half_turn = world.config().lidar.beams / 2;
  const auto forward = scanPoints(worldScan(world), mountOf(world));
  const auto turned = scanPoints(worldScan(world, half_turn), mountOf(world, half_turn));
  ASSERT_EQ(forward.size(), turned.size());
  const Pose2D robot = world.robot().pose;
  EXPECT_NEAR(nearestAhead(turned, robot, 0.6), nearestAhead(forward, robot, 0.6), 1e-5);
  EXPECT_NEAR(nearestAhead(forward, robot, 0.6), 1.0, 0.01);  // from the base's origin, not the scanner
  // Read as if it faced forward, the turned scanner would see the room behind the robot instead of the wall.
  EXPECT_GT(std::fabs(nearestAhead(scanPoints(worldScan(world, half_turn), mountOf(world)), robot, 0.6) - 1.0), 0.1);
}

TEST(ScanGuardTest, NoScanOrAStaleOneIsNeverUsed)
{
  ScanGuard guard(0.5, 0.6, 10.0);
  EXPECT_FALSE(guard.fresh(10.1));  // none yet
  EXPECT_NEAR(guard.age(10.3), 0.3, 1e-12);
  EXPECT_TRUE(std::isnan(guard.ahead(Pose2D(), 10.1)));
  ASSERT_TRUE(guard.setScan({{1.0, 0.0}}, 11.0));
  EXPECT_TRUE(guard.fresh(11.5));
  EXPECT_NEAR(guard.ahead(Pose2D(), 11.5), 1.0, 1e-12);
  EXPECT_FALSE(guard.fresh(11.51));  // older than scan_timeout: never used
  EXPECT_TRUE(std::isnan(guard.ahead(Pose2D(), 11.51)));
  EXPECT_FALSE(guard.setScan({{0.2, 0.0}}, 10.9));  // out of order: the newer scan stays
  EXPECT_NEAR(guard.ahead(Pose2D(), 11.2), 1.0, 1e-12);
  EXPECT_EQ(guard.age(10.0), 0.0);  // a clock behind the stamp is no negative age
  EXPECT_THROW(ScanGuard(0.0, 0.6, 0.0), lifelong_nav::ArgumentError);
  EXPECT_THROW(ScanGuard(0.5, 4.0, 0.0), lifelong_nav::ArgumentError);
}

TEST(ScanGuardTest, ScansCarriedForwardInTheOdomFrameIgnoreLocalisationJumps)
{
  // A wall 1.0 m ahead seen at odom (0, 0); the robot then drives 0.1 m while localisation moves map -> odom by
  // 0.3 m (an amcl correction). In odom the wall is 0.9 m ahead, as it truly is.
  ScanGuard guard(0.5, 0.6, 0.0);
  const Pose2D odom_at_scan{0, 0, 0}, odom_now{0.1, 0, 0};
  guard.setScan(scanPoints(lds01({1.0f, kInf, kInf, kInf}), odom_at_scan), 0.0);
  EXPECT_NEAR(guard.ahead(odom_now, 0.2), 0.9, 1e-6);
  // Placed in map with the map pose at the scan's stamp and compared with the map pose after the jump, the same
  // scan would be 0.3 m off: what keeping it in odom avoids.
  const Pose2D map_from_odom_after{0.3, 0, 0};
  ScanGuard in_map(0.5, 0.6, 0.0);
  in_map.setScan(scanPoints(lds01({1.0f, kInf, kInf, kInf}), odom_at_scan), 0.0);
  EXPECT_NEAR(in_map.ahead(compose(map_from_odom_after, odom_now), 0.2), 0.6, 1e-6);
}

TEST(MotionLimits, AStopIsImmediateAndTheRampResumesFromRest)
{
  FollowerController follower;
  ASSERT_TRUE(follower.setPath({{0, 0, 0}, {3.0, 0, 0}}, 0.0));
  BodyVelocity v;
  for (double t = 0.0; t < 1.0; t += 0.05)
    v = follower.update({0.0, 0, 0}, t);
  EXPECT_NEAR(v.linear, 0.22, 1e-9);
  v = follower.update({0.0, 0, 0}, 1.0, MotionLimit::Stop);
  EXPECT_EQ(v.linear, 0.0);
  EXPECT_EQ(v.angular, 0.0);
  v = follower.update({0.0, 0, 0}, 1.05);  // from rest, at the acceleration limit
  EXPECT_NEAR(v.linear, follower.params().max_linear_acceleration * 0.05, 1e-9);
  v = follower.update({0.0, 0, 0}, 1.1, MotionLimit::NoForward);
  EXPECT_EQ(v.linear, 0.0);
  // Held long enough, a robot that may not move is blocked, with the reason left to the caller.
  for (double t = 1.1; t < 12.0 && follower.state() == FollowerState::Following; t += 0.05)
    follower.update({0.0, 0, 0}, t, MotionLimit::Stop);
  EXPECT_EQ(follower.state(), FollowerState::Blocked);
}

TEST(MotionLimits, NoScanBringsTheRobotToRestWithinTheTimeoutAndZerosAheadDoNot)
{
  // The closed loop of path_follower_node in the open field: scans at 5 Hz for 2 s, then the lidar falls silent.
  for (const bool silent : {true, false})
  {
    World world(loadWorldFile(fixture("open_field.yaml")));
    FollowerController follower;
    ScanGuard guard(0.5, 0.6, world.time());
    follower.setPath({{0, 0, 0}, {3.0, 0, 0}}, world.time());
    double next_scan = 0.0, last_scan = 0.0, at_rest = -1.0;
    for (int i = 0; i < static_cast<int>(6.0 / kDt); ++i)
    {
      if (world.time() >= next_scan - 1e-9 && (!silent || world.time() < 2.0))
      {
        // Zeros ahead, as a driver publishes beams without a return; the rest of the scan as cast.
        LaserScanReadings s = worldScan(world);
        for (int b = -30; b <= 30; ++b)
          s.ranges[static_cast<size_t>((b + 360) % 360)] = 0.0f;
        guard.setScan(scanPoints(s, compose(world.robot().pose, mountOf(world))), world.time());
        last_scan = world.time();
        next_scan += 0.2;
      }
      if (i % kStepsPerControl == 0)
      {
        const double ahead = guard.ahead(world.robot().pose, world.time());
        const MotionLimit limit =
            std::isnan(ahead) ? MotionLimit::Stop : ahead < 0.24 ? MotionLimit::NoForward : MotionLimit::None;
        const BodyVelocity v = follower.update(world.robot().pose, world.time(), limit);
        world.setCommand(v.linear, v.angular);
      }
      world.step(kDt);
      const RobotState r = world.robot();
      const bool rest = std::fabs(r.velocity.linear) < 1e-3 && std::fabs(r.velocity.angular) < 1e-3;
      if (rest && at_rest < 0.0 && world.time() > last_scan)
        at_rest = world.time();
      else if (!rest)
        at_rest = -1.0;
    }
    if (silent)
    {
      ASSERT_GE(at_rest, 0.0) << "the robot still moves without scans";
      EXPECT_LT(at_rest - last_scan, 0.5 + 0.2);
      EXPECT_LT(world.robot().pose.x, 2.0 * 0.22 + 0.5 * 0.22 + 0.05);
    }
    else
    {
      EXPECT_EQ(follower.state(), FollowerState::Following);  // zeros ahead did not stop it
      EXPECT_GT(world.robot().pose.x, 1.0);
    }
  }
}

TEST(SafetyLimitsTest, RefusesLimitsTheFollowerCannotHold)
{
  FollowerParams burger;
  SafetyLimits limits;
  EXPECT_NO_THROW(limits.validate(burger));  // config/path_follower.yaml
  // 0.105 m + 0.22² / (2 · 1.0) m + 0.22 / 20 m
  EXPECT_NEAR(limits.leastStopDistance(burger), 0.105 + 0.0242 + 0.011, 1e-12);
  FollowerParams waffle = burger;
  waffle.max_linear_speed = 0.26;
  SafetyLimits waffle_limits = limits;
  waffle_limits.footprint_radius = 0.26;  // config/path_follower_waffle.yaml
  try
  {
    waffle_limits.validate(waffle);
    ADD_FAILURE() << "a Waffle's footprint with the Burger's stop distance was accepted";
  }
  catch (const lifelong_nav::ArgumentError& e)
  {
    EXPECT_NE(std::string(e.what()).find("obstacle_stop_distance"), std::string::npos) << e.what();
  }
  waffle_limits.obstacle_stop_distance = 0.35;  // config/path_follower_waffle.yaml
  EXPECT_NO_THROW(waffle_limits.validate(waffle));
  waffle_limits.obstacle_stop_distance = 0.0;  // no safety stop: nothing to hold
  EXPECT_NO_THROW(waffle_limits.validate(waffle));
  FollowerParams twitchy = burger;
  twitchy.heading_gain = 25.0;
  EXPECT_THROW(limits.validate(twitchy), lifelong_nav::ArgumentError);
  SafetyLimits bad = limits;
  bad.scan_timeout = 0.0;
  EXPECT_THROW(bad.validate(burger), lifelong_nav::ArgumentError);
  bad = limits;
  bad.footprint_radius = -0.1;
  EXPECT_THROW(bad.validate(burger), lifelong_nav::ArgumentError);
}

namespace
{
// Drive at the wall of wall_ahead.yaml with the safety stop of path_follower_node and a scan every `scan_period`
// (s); returns the contacts made. `carry` keeps each scan where it was seen (odom frame) so the robot's travel
// carries it forward, else it is taken as is, as if seen from where the robot is now.
uint32_t approachWithSlowScans(double scan_period, bool carry, double* final_range)
{
  World world(loadWorldFile(fixture("wall_ahead.yaml")));  // wall face at x = 1.0
  FollowerController follower;
  follower.setPath({{0, 0, 0}, {3.0, 0, 0}}, world.time());
  const double stop_distance = 0.24, cone = 0.6;  // config/path_follower.yaml
  std::vector<Point2D> seen;  // odom frame when carried, else the robot's frame at the scan
  double next_scan = 0.0;
  for (int i = 0; i < static_cast<int>(8.0 / kDt); ++i)
  {
    if (world.time() >= next_scan - 1e-9)
    {
      seen = scanPoints(worldScan(world), carry ? compose(world.robot().pose, mountOf(world)) : mountOf(world));
      next_scan += scan_period;
    }
    if (i % kStepsPerControl == 0)
    {
      const Pose2D robot = world.robot().pose;
      const double ahead = nearestAhead(seen, carry ? robot : Pose2D(), cone);
      const BodyVelocity v =
          follower.update(robot, world.time(), ahead < stop_distance ? MotionLimit::NoForward : MotionLimit::None);
      world.setCommand(v.linear, v.angular);
    }
    world.step(kDt);
  }
  *final_range = nearestAhead(scanPoints(worldScan(world), mountOf(world)), Pose2D(), cone);
  return world.contactCount();
}
}  // namespace

TEST(ObstacleStop, AScanCarriedForwardStopsShortOfTheWallThoughTheScannerIsSlow)
{
  // 1.5 s between scans is 0.33 m of travel at 0.22 m/s, more than the 0.135 m between the stop distance and contact
  // (the base's origin sits 0.105 m from the wall when the Burger's radius touches it).
  double range = 0.0;
  EXPECT_EQ(approachWithSlowScans(1.5, true, &range), 0u);
  EXPECT_LT(range, 0.24);
  EXPECT_GT(range, 0.19);  // stopped within a control step or two of the stop distance, not short of it
  // Taken at face value the same scans let the robot drive into the wall: what the carrying forward is for.
  EXPECT_GT(approachWithSlowScans(1.5, false, &range), 0u);
  // At the simulator's 5 Hz it stops in the same place.
  EXPECT_EQ(approachWithSlowScans(0.2, true, &range), 0u);
  EXPECT_GT(range, 0.19);
}
