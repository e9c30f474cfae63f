// The exploration policy (exploration.h): the run's memory, each registered rule, and ε-greedy with them.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/exploration.h"
#include "lifelong_nav/profiles.h"

using namespace lifelong_nav;

namespace
{
const std::string kMaps = std::string(LN_SOURCE_DIR) + "/maps/";

DqnConfig tiny()
{
  DqnConfig c;
  c.hidden = 16;
  c.episodes = 1;
  return c;
}

std::unique_ptr<ExplorationRule> rule(const std::string& key, const ExplorationView& view)
{
  for (const ExplorationEntry& e : explorationRules())
    if (key == e.key)
      return e.make(view);
  ADD_FAILURE() << "no rule " << key;
  return nullptr;
}
}  // namespace

TEST(Exploration, EveryRuleIsAnOptionWithItsOwnKey)
{
  std::set<std::string> keys, options;
  for (const ExplorationEntry& e : explorationRules())
  {
    EXPECT_TRUE(keys.insert(e.key).second) << e.key;
    EXPECT_TRUE(options.insert(e.option).second) << e.option;
    bool listed = false;
    for (const ConfigOption& o : configOptions())
      listed = listed || std::string(o.name) == e.option;
    EXPECT_TRUE(listed) << e.option << " is no training option";
    const TopoMap map = TopoMap::load(kMaps + "house.yaml");
    EXPECT_TRUE(resolveConfig("paper", map, { { e.option, "1" } }).explores(e.key));
    EXPECT_FALSE(resolveConfig("fast", map, { { e.option, "0" } }).explores(e.key));
    EXPECT_THROW(resolveConfig("paper", map, { { e.option, "2" } }), ArgumentError);
  }
}

TEST(Exploration, RunMemoryKnowsEveryMoveMadeAndEveryDestinationReached)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  RunMemory run(map);
  const int home = map.find("Home"), g = map.goals()[1];
  EXPECT_EQ(run.movedTo(home, 0), -1);
  run.record(home, Action::Left, g);
  run.record(home, Action::Left, g);
  EXPECT_EQ(run.movedTo(home, 0), g);
  EXPECT_TRUE(run.reached(g));
  EXPECT_FALSE(run.reached(map.goals()[0]));
  EXPECT_EQ(run.goalsReached(), 1);
}

TEST(Exploration, SafeRuleSkipsTheDeadEndsTheReplayHasSeen)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  DqnAgent agent(mdp, tiny(), 0);
  RunMemory run(map);
  const auto safe = rule("explore_safe", { &mdp, &agent, &run });
  const int home = map.find("Home");
  int into_u = -1;
  for (int a = 0; a < kNumActions; ++a)
    if (mdp.transition(home, static_cast<Action>(a)) == map.unknownState())
      into_u = a;
  ASSERT_GE(into_u, 0);
  uint8_t excluded[kNumActions] = {};
  safe->excludeRandom(home, excluded);
  for (int a = 0; a < kNumActions; ++a)
    EXPECT_EQ(excluded[a], 0) << "nothing seen yet";
  Transition t;
  t.state = home;
  t.action = static_cast<uint8_t>(into_u);
  t.next = map.unknownState();
  t.goal = map.goals()[0];
  agent.remember(t);
  safe->excludeRandom(home, excluded);
  for (int a = 0; a < kNumActions; ++a)
    EXPECT_EQ(excluded[a], a == into_u ? 1 : 0);
}

TEST(Exploration, UnreachedRuleExploresThroughoutTowardsAGoalNoMoveHasReached)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  DqnAgent agent(mdp, tiny(), 0);
  RunMemory run(map);
  const auto unreached = rule("explore_unreached", { &mdp, &agent, &run });
  const int g = map.goals()[2];
  EXPECT_EQ(unreached->episodeEpsilon(g, 0.1), 1.0);
  run.record(map.find("Home"), Action::Forward, g);
  EXPECT_EQ(unreached->episodeEpsilon(g, 0.1), 0.1);
}

TEST(Exploration, LoopBreakingGivesWayOnlyToAMoveNotKnownToLeadBack)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  DqnAgent agent(mdp, tiny(), 0);
  RunMemory run(map);
  const auto loops = rule("break_loops", { &mdp, &agent, &run });
  const int home = map.find("Home"), g = map.goals()[0];
  // A walk Home → child; the greedy move back to Home, once made, closes a loop.
  int a_out = 0;
  while (mdp.transition(home, static_cast<Action>(a_out)) == map.unknownState())
    ++a_out;
  const int child = mdp.transition(home, static_cast<Action>(a_out));
  Episode walk(mdp, home, g == child ? map.goals()[1] : g);
  walk.step(static_cast<Action>(a_out));
  EXPECT_EQ(loops->greedyMove(walk, Action::Backward), Action::Backward) << "not yet known to lead back";
  run.record(child, Action::Backward, home);
  const Action other = loops->greedyMove(walk, Action::Backward);
  EXPECT_NE(other, Action::Backward);
  float q[kNumActions];
  agent.qValues(child, walk.goal(), q);
  for (int a = 0; a < kNumActions; ++a)  // the best-valued of the moves not known to close a loop
    if (a != static_cast<int>(Action::Backward))
    {
      EXPECT_LE(q[a], q[static_cast<int>(other)]) << a;
    }
  for (int a = 0; a < kNumActions; ++a)
    run.record(child, static_cast<Action>(a), a == static_cast<int>(Action::Backward) ? home : map.unknownState());
  EXPECT_EQ(loops->greedyMove(walk, Action::Left), Action::Left) << "every move closes a loop: greedy stays";
}

TEST(Exploration, UntriedRuleDrawsAmongMovesNeverMadeWhileOneIsOpen)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  DqnAgent agent(mdp, tiny(), 0);
  RunMemory run(map);
  const auto untried = rule("explore_untried", { &mdp, &agent, &run });
  const int home = map.find("Home");
  run.record(home, Action::Left, 1);
  run.record(home, Action::Right, 2);
  uint8_t excluded[kNumActions] = { 0, 0, 0, 1 };  // an earlier rule keeps Backward out
  untried->excludeRandom(home, excluded);
  EXPECT_EQ(excluded[0], 1);
  EXPECT_EQ(excluded[1], 1);
  EXPECT_EQ(excluded[2], 0) << "Forward, never made, is the one left";
  EXPECT_EQ(excluded[3], 1);
  run.record(home, Action::Forward, 3);
  uint8_t again[kNumActions] = { 0, 0, 0, 1 };
  untried->excludeRandom(home, again);
  EXPECT_EQ(again[0] + again[1] + again[2], 0) << "no open move is untried: the draw is left as it was";
}

TEST(Exploration, EpsilonGreedyWithTheSafeRuleNeverDrawsAKnownDeadEnd)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  DqnConfig c = tiny();
  c.exploration.insert("explore_safe");
  DqnAgent agent(mdp, c, 0);
  RunMemory run(map);
  const ExplorationPolicy policy(c, { &mdp, &agent, &run });
  const int home = map.find("Home");
  for (int a = 0; a < kNumActions; ++a)
    if (mdp.transition(home, static_cast<Action>(a)) == map.unknownState())
    {
      Transition t;
      t.state = home;
      t.action = static_cast<uint8_t>(a);
      t.next = map.unknownState();
      agent.remember(t);
    }
  Episode walk(mdp, home, map.goals()[0]);
  Rng rng(4);
  int random = 0;
  for (int k = 0; k < 200; ++k)
  {
    bool explored = false;
    const Action a = policy.choose(walk, 1.0, rng, explored);
    random += explored;
    EXPECT_NE(mdp.transition(home, a), map.unknownState());
  }
  EXPECT_EQ(random, 200);
  bool explored = true;
  EXPECT_EQ(policy.choose(walk, 0.0, rng, explored), agent.greedy(home, walk.goal()));
  EXPECT_FALSE(explored);
}
