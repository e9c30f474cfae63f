// The episode rules (episode_rules.h): rewards of stored moves, hindsight goals, schedules, starts, the move store.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/episode_rules.h"

using namespace lifelong_nav;

namespace
{
const std::string kMaps = std::string(LN_SOURCE_DIR) + "/maps/";
}

TEST(EpisodeRules, RelabelledMovesTakeTheirRewardFromTheirNextState)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  const Rewards& R = mdp.rewards();
  Transition t;
  t.state = map.find("Home");
  t.next = map.goals()[0];
  t.goal = map.goals()[1];
  EXPECT_EQ(stepReward(mdp, t.state, 0), static_cast<float>(R.step));
  Transition h = relabelled(mdp, t, map.goals()[0], false);
  EXPECT_EQ(h.reward, static_cast<float>(R.goal));
  EXPECT_EQ(h.done, 1);
  h = relabelled(mdp, t, map.goals()[2], false);
  EXPECT_EQ(h.reward, stepReward(mdp, t.state, t.action));
  EXPECT_EQ(h.done, 0);
  EXPECT_EQ(relabelled(mdp, t, map.goals()[2], true).reward, static_cast<float>(R.revisit));
  t.next = map.unknownState();
  h = relabelled(mdp, t, map.goals()[2], false);
  EXPECT_EQ(h.reward, static_cast<float>(R.unknown));
  EXPECT_EQ(h.done, 1);
}

TEST(EpisodeRules, MarkovRewardsStoreTheStepRewardForARevisit)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  StepResult r;
  r.next = map.find("Home");
  r.reward = mdp.rewards().revisit;
  r.revisit = true;  // as Episode::step() marks a non-terminal step into a visited node
  DqnConfig c;
  bool revisit = false;
  Transition t = storedMove(mdp, c, 1, map.goals()[0], Action::Backward, r, revisit);
  EXPECT_TRUE(revisit);
  EXPECT_EQ(t.reward, static_cast<float>(mdp.rewards().revisit));
  c.markov_rewards = true;
  t = storedMove(mdp, c, 1, map.goals()[0], Action::Backward, r, revisit);
  EXPECT_FALSE(revisit);
  EXPECT_EQ(t.reward, stepReward(mdp, 1, static_cast<int>(Action::Backward)));
  r.terminal = true;
  r.revisit = false;
  r.reward = mdp.rewards().goal;
  t = storedMove(mdp, c, 1, map.goals()[0], Action::Left, r, revisit);
  EXPECT_EQ(t.done, 1);
  EXPECT_EQ(t.reward, static_cast<float>(mdp.rewards().goal));
}

TEST(EpisodeRules, HindsightGoalsAreEveryOtherGoalOrKDraws)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  Transition t;
  t.state = map.goals()[3];
  t.goal = map.goals()[0];
  DqnConfig c;
  Rng rng(0);
  std::vector<int> goals;
  hindsightGoals(mdp, c, t, rng, goals);
  EXPECT_TRUE(goals.empty());
  c.her_goals = -1;
  hindsightGoals(mdp, c, t, rng, goals);
  EXPECT_EQ(goals.size(), map.goals().size() - 2);
  EXPECT_EQ(std::count(goals.begin(), goals.end(), t.goal) + std::count(goals.begin(), goals.end(), t.state), 0);
  c.her_goals = 4;
  hindsightGoals(mdp, c, t, rng, goals);
  EXPECT_LE(goals.size(), 4u);
  c.fixed_goal = t.goal;
  hindsightGoals(mdp, c, t, rng, goals);
  EXPECT_TRUE(goals.empty()) << "the single-goal network has nothing to relabel";
}

TEST(EpisodeRules, LearningRateDecaysOnlyAfterTheEpsilonSchedule)
{
  DqnConfig c;
  c.episodes = 100;
  c.epsilon_decay_episodes = 10;
  c.adam.learning_rate = 0.01;
  const EpisodeSchedule fixed(c);
  EXPECT_FALSE(fixed.decaysLearningRate());
  EXPECT_EQ(fixed.learningRate(50), 0.01);
  EXPECT_NEAR(fixed.decay(), epsilonDecayFactor(1.0, 0.1, 10), 1e-15);
  EXPECT_EQ(fixed.next(0.1), 0.1) << "floored at epsilon_min";
  c.lr_decay_episodes = 20;
  const EpisodeSchedule decaying(c);
  EXPECT_EQ(decaying.learningRate(10), 0.01);
  EXPECT_NEAR(decaying.learningRate(30), 0.01 / 2.0, 1e-15);
  EXPECT_NEAR(decaying.learningRate(50), 0.01 / 3.0, 1e-15);
}

TEST(EpisodeRules, TheSingleGoalNetworkNeverStartsAtItsGoal)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  DqnConfig c;
  c.fixed_goal = map.goals()[0];
  const EpisodeStarts starts(mdp, c);
  Rng rng(3);
  for (int k = 0; k < 100; ++k)
  {
    const auto sg = starts.draw(rng);
    EXPECT_EQ(sg.second, c.fixed_goal);
    EXPECT_NE(sg.first, c.fixed_goal);
  }
}

TEST(EpisodeRules, WithTheReturnBoundMovesWaitForTheEndOfTheirEpisode)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  DqnConfig c;
  c.hidden = 8;
  c.episodes = 1;
  c.markov_rewards = true;
  c.return_bound = true;
  DqnAgent agent(mdp, c, 0);
  MoveStore store(mdp, agent.config(), agent);
  Rng rng(0);
  const int home = map.find("Home");
  int a = 0;
  while (mdp.transition(home, static_cast<Action>(a)) == map.unknownState())
    ++a;
  Transition t;
  t.state = home;
  t.action = static_cast<uint8_t>(a);
  t.next = mdp.transition(home, static_cast<Action>(a));
  t.goal = t.next;
  t.done = 1;
  store.add(t, false, rng);
  EXPECT_EQ(agent.replay().size(), 0u);
  store.endEpisode(rng);
  ASSERT_EQ(agent.replay().size(), 1u);
  EXPECT_EQ(agent.replay()[0].horizon, map.goalIndex(t.next) >= 0 ? 1 : 0);
}
