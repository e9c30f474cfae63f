// NavMdp / Episode: transitions, eq. 8 rewards, eq. 6 termination and the one-hot input, checked by hand on small.yaml.
#include <gtest/gtest.h>

#include <map>

#include "lifelong_nav/mdp.h"

using namespace lifelong_nav;

namespace
{
class SmallMap : public ::testing::Test
{
protected:
  SmallMap() : map_(TopoMap::load(std::string(LN_SOURCE_DIR) + "/test/fixtures/maps/small.yaml")), mdp_(map_)
  {
  }
  int s(const char* name) const
  {
    return map_.find(name);
  }
  TopoMap map_;
  NavMdp mdp_;
};
}  // namespace

TEST_F(SmallMap, TransitionsFollowBranchesParentsAndU)
{
  const int u = map_.unknownState();
  EXPECT_EQ(mdp_.transition(s("Home"), Action::Forward), s("V1"));
  EXPECT_EQ(mdp_.transition(s("Home"), Action::Left), u);
  EXPECT_EQ(mdp_.transition(s("Home"), Action::Right), u);
  EXPECT_EQ(mdp_.transition(s("Home"), Action::Backward), u);  // backward at Home
  EXPECT_EQ(mdp_.transition(s("V1"), Action::Left), s("D1"));
  EXPECT_EQ(mdp_.transition(s("V1"), Action::Forward), s("V2"));
  EXPECT_EQ(mdp_.transition(s("V1"), Action::Right), s("D2"));
  EXPECT_EQ(mdp_.transition(s("V1"), Action::Backward), s("Home"));
  EXPECT_EQ(mdp_.transition(s("V2"), Action::Right), u);  // no right child
  EXPECT_EQ(mdp_.transition(s("D3"), Action::Backward), s("V2"));
  EXPECT_EQ(mdp_.transition(s("D3"), Action::Forward), u);
  EXPECT_EQ(mdp_.transition(s("V3"), Action::Backward), s("V2"));
  for (int a = 0; a < kNumActions; ++a)
    EXPECT_EQ(mdp_.transition(u, static_cast<Action>(a)), u);  // U is absorbing
}

TEST_F(SmallMap, ShortestEpisodeEarnsStepRewardsThenGoal)
{
  Episode ep(mdp_, s("Home"), s("D3"));
  StepResult r = ep.step(Action::Forward);
  EXPECT_EQ(r.next, s("V1"));
  EXPECT_DOUBLE_EQ(r.reward, -1.0);
  EXPECT_FALSE(r.done());
  r = ep.step(Action::Forward);
  EXPECT_DOUBLE_EQ(r.reward, -1.0);
  r = ep.step(Action::Left);
  EXPECT_EQ(r.next, s("D3"));
  EXPECT_DOUBLE_EQ(r.reward, 100.0);
  EXPECT_TRUE(r.terminal);
  EXPECT_FALSE(r.truncated);
  EXPECT_TRUE(ep.done());
  EXPECT_TRUE(ep.reachedGoal());
  EXPECT_DOUBLE_EQ(ep.totalReward(), 98.0);
  EXPECT_EQ(ep.path(), (std::vector<int>{ s("Home"), s("V1"), s("V2"), s("D3") }));
  EXPECT_THROW(ep.step(Action::Backward), ArgumentError);
}

TEST_F(SmallMap, RevisitCostsTenAndUnknownEndsWithMinusHundred)
{
  Episode ep(mdp_, s("D1"), s("D2"));
  EXPECT_DOUBLE_EQ(ep.step(Action::Backward).reward, -1.0);  // D1 -> V1
  EXPECT_DOUBLE_EQ(ep.step(Action::Left).reward, -10.0);     // V1 -> D1, the start, already visited
  EXPECT_DOUBLE_EQ(ep.step(Action::Backward).reward, -10.0); // D1 -> V1 again
  const StepResult r = ep.step(Action::Backward);            // V1 -> Home, new
  EXPECT_DOUBLE_EQ(r.reward, -1.0);
  const StepResult bad = ep.step(Action::Left);  // Home has no left child
  EXPECT_EQ(bad.next, map_.unknownState());
  EXPECT_DOUBLE_EQ(bad.reward, -100.0);
  EXPECT_TRUE(bad.terminal);
  EXPECT_FALSE(ep.reachedGoal());
}

TEST_F(SmallMap, EpisodeIsTruncatedAfterNumStatesSteps)
{
  Episode ep(mdp_, s("Home"), s("D1"));
  StepResult r;
  for (int i = 0; i < mdp_.maxSteps(); ++i)
  {
    ASSERT_FALSE(ep.done()) << "ended early at step " << i;
    r = ep.step(i % 2 == 0 ? Action::Forward : Action::Backward);  // Home <-> V1 forever
  }
  EXPECT_EQ(mdp_.maxSteps(), 8);  // |S| = 7 nodes + U
  EXPECT_EQ(ep.steps(), 8);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminal);  // a truncation still bootstraps from s'
  EXPECT_TRUE(ep.done());
  EXPECT_DOUBLE_EQ(ep.totalReward(), -1.0 - 7 * 10.0);
}

TEST_F(SmallMap, OneHotEncodingIsStateThenGoal)
{
  EXPECT_EQ(mdp_.inputSize(), 11);  // |S| + |G| = 8 + 3
  const auto idx = mdp_.inputIndices(s("V2"), s("D2"));
  EXPECT_EQ(idx.first, s("V2"));
  EXPECT_EQ(idx.second, 8 + 1);  // D2 is the second goal
  const std::vector<float> x = mdp_.encode(map_.unknownState(), s("D3"));
  ASSERT_EQ(x.size(), 11u);
  for (size_t i = 0; i < x.size(); ++i)
    EXPECT_FLOAT_EQ(x[i], (i == 7 || i == 10) ? 1.0f : 0.0f) << "index " << i;
  EXPECT_THROW(mdp_.inputIndices(s("V1"), s("V2")), ArgumentError);  // V2 is not a goal
}

TEST_F(SmallMap, StartGoalSamplingCoversEveryPairUniformlyAndIsSeeded)
{
  Rng rng(7);
  std::map<std::pair<int, int>, int> counts;
  const int n = 18000;
  for (int i = 0; i < n; ++i)
  {
    const auto p = mdp_.sampleStartGoal(rng);
    ASSERT_NE(p.first, p.second);
    ASSERT_TRUE(p.first == map_.home() || map_.goalIndex(p.first) >= 0);
    ASSERT_GE(map_.goalIndex(p.second), 0);
    ++counts[p];
  }
  ASSERT_EQ(counts.size(), 9u);  // 4 starts x 3 goals - 3 same
  for (const auto& kv : counts)
    EXPECT_NEAR(kv.second, n / 9.0, 0.1 * n / 9.0);
  Rng a(42), b(42);
  for (int i = 0; i < 100; ++i)
    EXPECT_EQ(mdp_.sampleStartGoal(a), mdp_.sampleStartGoal(b));
}

TEST(Actions, NamesRoundTrip)
{
  for (int a = 0; a < kNumActions; ++a)
    EXPECT_EQ(static_cast<int>(actionFromString(toString(static_cast<Action>(a)))), a);
  EXPECT_THROW(actionFromString("up"), ArgumentError);
}
