#include <gtest/gtest.h>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/replay_buffer.h"

using namespace lifelong_nav;

TEST(ReplayBuffer, OverwritesTheOldestWhenFull)
{
  ReplayBuffer rb(3);
  for (int i = 0; i < 5; ++i)
  {
    Transition t;
    t.state = i;
    rb.add(t);
  }
  EXPECT_EQ(rb.size(), 3u);
  std::vector<int> states;
  for (size_t i = 0; i < rb.size(); ++i)
    states.push_back(rb[i].state);
  std::sort(states.begin(), states.end());
  EXPECT_EQ(states, (std::vector<int>{2, 3, 4}));
}

TEST(ReplayBuffer, SamplesInRangeAndDeterministically)
{
  ReplayBuffer rb(100);
  for (int i = 0; i < 10; ++i)
    rb.add(Transition());
  Rng r1(5), r2(5);
  std::vector<uint32_t> a, b;
  rb.sample(r1, 1000, a);
  rb.sample(r2, 1000, b);
  EXPECT_EQ(a, b);
  std::vector<int> hits(10, 0);
  for (uint32_t i : a)
  {
    ASSERT_LT(i, 10u);
    ++hits[i];
  }
  for (int h : hits)
    EXPECT_GT(h, 50);
}

TEST(ReplayBuffer, RefusesZeroCapacity)
{
  EXPECT_THROW(ReplayBuffer(0), ArgumentError);
}
