// A node that cannot start waits longer after each failure in a row (respawn_backoff.h, docs/ros_api.md).
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "lifelong_nav/respawn_backoff.h"

using namespace lifelong_nav;

namespace
{
std::string freshFile(const std::string& name)
{
  const std::string d = testing::TempDir() + "/respawn_backoff_" + name;
  std::system(("rm -rf " + d).c_str());
  return d + "/deep/folder/state";
}
}  // namespace

TEST(RespawnBackoff, DoublesWithEachFailureInARowUpToTheCap)
{
  const std::string f = freshFile("doubles");
  double t = 1000.0;
  const double expected[] = { 1, 2, 4, 8, 16, 32, 60, 60 };
  for (double d : expected)
  {
    EXPECT_DOUBLE_EQ(recordStartFailure(f, t), d);
    t += d + 1.0;  // the node sleeps, exits, roslaunch respawns it a second later
  }
  struct stat st;
  EXPECT_EQ(::stat(f.c_str(), &st), 0);
}

TEST(RespawnBackoff, AStartOrALongQuietStartsAgain)
{
  const std::string f = freshFile("reset");
  EXPECT_DOUBLE_EQ(recordStartFailure(f, 100.0), 1.0);
  EXPECT_DOUBLE_EQ(recordStartFailure(f, 102.0), 2.0);
  clearStartFailures(f);
  EXPECT_DOUBLE_EQ(recordStartFailure(f, 105.0), 1.0);
  EXPECT_DOUBLE_EQ(recordStartFailure(f, 106.0), 2.0);
  EXPECT_DOUBLE_EQ(recordStartFailure(f, 106.0 + kRespawnBackoffReset + 1.0), 1.0);
  EXPECT_DOUBLE_EQ(recordStartFailure(f, 50.0), 1.0);  // the clock went back
}

TEST(RespawnBackoff, ACorruptOrUnwritableStateCountsAsTheFirstFailure)
{
  const std::string f = freshFile("corrupt");
  EXPECT_DOUBLE_EQ(recordStartFailure(f, 10.0), 1.0);
  std::ofstream(f) << "failures -5 last nan\n";
  EXPECT_DOUBLE_EQ(recordStartFailure(f, 11.0), 1.0);
  EXPECT_DOUBLE_EQ(recordStartFailure("/proc/nope/state", 11.0), 1.0);
}

TEST(RespawnBackoff, TheStateFileIsUnderRosHomeByNodeName)
{
  ::setenv("ROS_HOME", "/tmp/rh", 1);
  EXPECT_EQ(backoffStateFile("/dqn_planner"), "/tmp/rh/lifelong_nav/backoff/_dqn_planner");
  EXPECT_EQ(backoffStateFile("/ns/a\nb"), "/tmp/rh/lifelong_nav/backoff/_ns_a_b");
}
