// The simulator's clock rules (include/lifelong_nav/sim/pacing.h), without ROS.
#include <gtest/gtest.h>

#include <cmath>

#include "lifelong_nav/sim/pacing.h"

using namespace lifelong_nav::sim;

TEST(Periodic, RunsOnItsPeriodAndSkipsWhatALateLoopMissed)
{
  Periodic p(100, 100);
  EXPECT_FALSE(p.due(99));
  EXPECT_TRUE(p.due(100));
  p.ran(100);
  EXPECT_EQ(p.next(), 200);
  p.ran(201);  // on time, a step past
  EXPECT_EQ(p.next(), 300);
  p.ran(750);  // the loop fell behind by four periods: one output, then the next period after now
  EXPECT_EQ(p.next(), 800);
  Periodic zero(0, 5);
  zero.ran(42);
  EXPECT_TRUE(zero.due(42));  // a zero period is due every step, never a division by zero
}

TEST(Pacer, SleepsToKeepTheFactorAndReanchorsWhenFarBehind)
{
  Pacer half(0.5, 0, 10.0);  // 1 s of sim time per 2 s of wall time
  Pacer::Decision d = half.after(500000000, 10.2);  // 0.5 s sim is due at wall 11.0
  EXPECT_NEAR(d.sleep_s, 0.8, 1e-9);
  EXPECT_FALSE(d.behind);
  d = half.after(1000000000, 12.1);  // due at 12.0: 0.1 s late, within the lag allowed
  EXPECT_EQ(d.sleep_s, 0.0);
  EXPECT_FALSE(d.behind);
  d = half.after(1500000000, 13.5);  // due at 13.0: 0.5 s late, re-anchored at (1.5 s, 13.5)
  EXPECT_TRUE(d.behind);
  d = half.after(1600000000, 13.5);  // 0.1 s sim past the new anchor: 0.2 s of wall
  EXPECT_NEAR(d.sleep_s, 0.2, 1e-9);
  Pacer lockstep(0.0, 0, 0.0);  // factor 0: as fast as possible, never a sleep
  d = lockstep.after(1000000000000, 0.0);
  EXPECT_EQ(d.sleep_s, 0.0);
  EXPECT_FALSE(d.behind);
}

TEST(ClockCap, OnlyWherePaceWouldExceedIt)
{
  EXPECT_DOUBLE_EQ(clockMinWallPeriod(200.0, 0.0, 1000.0), 0.005);  // lockstep / as fast as possible
  EXPECT_DOUBLE_EQ(clockMinWallPeriod(200.0, 1.0, 1000.0), 0.005);  // 1000 steps per wall second > 200
  EXPECT_DOUBLE_EQ(clockMinWallPeriod(200.0, 0.1, 1000.0), 0.0);    // 100 per wall second: every step
  EXPECT_DOUBLE_EQ(clockMinWallPeriod(0.0, 0.0, 1000.0), 0.0);      // no cap
}

TEST(ResumeStart, StartsPastAnythingTheOldClockCanHaveReached)
{
  // Saved at 100 s (sim) at wall 50, pace 2: 3 s of wall later the old clock is at most 106; start 100 + 12 + 1.
  EXPECT_DOUBLE_EQ(resumeStart(100.0, 50.0, 2.0, 53.0), 113.0);
  EXPECT_DOUBLE_EQ(resumeStart(100.0, 50.0, 2.0, 1000.0), 100.0 + 2.0 * 60.0 * 2.0 + 1.0);  // at most 60 s counted
  EXPECT_DOUBLE_EQ(resumeStart(100.0, 50.0, 1e9, 51.0), 100.0 + 2.0 * 1.0 * 1e5 + 1.0);      // pace capped
  EXPECT_DOUBLE_EQ(resumeStart(100.0, 50.0, -3.0, 51.0), 101.0);                              // no negative pace
  EXPECT_DOUBLE_EQ(resumeStart(100.0, 60.0, 2.0, 50.0), 101.0);  // a save "in the future": no time since
  EXPECT_LT(resumeStart(0.0, 50.0, 2.0, 51.0), 0.0);             // nothing to continue
  EXPECT_LT(resumeStart(NAN, 50.0, 2.0, 51.0), 0.0);
}

TEST(ResumeSaver, TwiceASecondWithThePaceSinceTheLastSave)
{
  ResumeSaver r(10.0, 100.0);
  EXPECT_FALSE(r.due(100.4));
  EXPECT_TRUE(r.due(100.5));
  EXPECT_DOUBLE_EQ(r.save(12.0, 100.5), 4.0);  // 2 s of sim in 0.5 s of wall
  EXPECT_FALSE(r.due(100.9));
  EXPECT_DOUBLE_EQ(r.save(12.5, 101.0), 1.0);
}

TEST(Lockstep, WaitsForControllersThatCommandedAndGivesUpOnQuietOnes)
{
  Lockstep l;
  l.setPeriod(60);
  EXPECT_FALSE(l.lagging(1000));  // nobody has commanded: nothing to wait for
  l.commanded("/follower", 0);
  l.commanded("/teleop", 30);
  EXPECT_FALSE(l.lagging(60));  // 60 past /follower's last command: still allowed
  EXPECT_TRUE(l.lagging(61));
  std::vector<std::string> quiet = l.giveUp(95);  // /follower is 95 behind, /teleop 65: both given up
  EXPECT_EQ(quiet, (std::vector<std::string>{ "/follower", "/teleop" }));
  EXPECT_FALSE(l.lagging(10000));  // quiet ones are not waited for
  l.commanded("/follower", 10000);  // until they command again
  EXPECT_TRUE(l.lagging(10061));
  EXPECT_EQ(l.giveUp(10050), std::vector<std::string>{});
}

TEST(Lockstep, NewcomersAreWaitedForOncePerPublisherCount)
{
  Lockstep l;
  EXPECT_FALSE(l.newcomers(0));
  EXPECT_TRUE(l.newcomers(1));   // a publisher with no command yet
  EXPECT_FALSE(l.newcomers(1));  // that count was waited for already
  l.commanded("/a", 0);
  EXPECT_FALSE(l.newcomers(1));
  EXPECT_TRUE(l.newcomers(2));
  EXPECT_EQ(l.controllers(), 1u);
  EXPECT_FALSE(l.newcomers(0));  // every publisher gone: the controllers are forgotten
  EXPECT_EQ(l.controllers(), 0u);
}
