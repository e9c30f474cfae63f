// The training loop: eq. 5 schedule, done only at goal/U (truncation bootstraps), determinism per seed,
// hooks, hindsight relabelling, and that both profiles actually learn small maps.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/profiles.h"

using namespace lifelong_nav;

namespace
{
const std::string kDir = std::string(LN_SOURCE_DIR) + "/test/fixtures/dqn/";
const std::string kMaps = std::string(LN_SOURCE_DIR) + "/maps/";

DqnConfig tinyConfig(int episodes)
{
  DqnConfig c;
  c.hidden = 16;
  c.episodes = episodes;
  return c;
}
}  // namespace

TEST(Dqn, EpsilonDecayFollowsEquation5)
{
  EXPECT_NEAR(epsilonDecayFactor(1.0, 0.1, 2200), 0.999, 1e-4);    // paper: 0.999
  EXPECT_NEAR(epsilonDecayFactor(1.0, 0.1, 12000), 0.9998, 2e-5);  // paper: 0.9998
  EXPECT_NEAR(epsilonDecayFactor(1.0, 0.1, 56000), 0.999956, 5e-6);
  const TopoMap map = TopoMap::load(kDir + "tiny.yaml");
  const NavMdp mdp(map);
  DqnConfig c = tinyConfig(200);
  c.updates_per_step = 0;  // schedule only
  DqnAgent agent(mdp, c, 0);
  Trainer trainer(mdp, agent, 0);
  const TrainingRun r = trainer.run();
  ASSERT_EQ(r.episodes_log.size(), 200u);
  EXPECT_DOUBLE_EQ(r.episodes_log.front().epsilon, 1.0);
  EXPECT_NEAR(r.episodes_log.back().epsilon, 0.1 / trainer.epsilonDecay(), 1e-9);
  EXPECT_NEAR(trainer.epsilon(), 0.1, 1e-9);
}

TEST(Dqn, DoneOnlyAtGoalOrUnknownAndTruncationBootstraps)
{
  const TopoMap map = TopoMap::load(kDir + "tiny.yaml");
  const NavMdp mdp(map);
  DqnConfig c = tinyConfig(300);
  c.updates_per_step = 0;
  DqnAgent agent(mdp, c, 1);
  Trainer trainer(mdp, agent, 1);
  int truncated = 0;
  trainer.setEpisodeCallback([&](const EpisodeRecord& r) {
    if (!r.success && r.steps == mdp.maxSteps())
      ++truncated;
  });
  trainer.run();
  const ReplayBuffer& rb = agent.replay();
  ASSERT_GT(rb.size(), 0u);
  for (size_t i = 0; i < rb.size(); ++i)
  {
    const Transition& t = rb[i];
    const bool terminal = t.next == t.goal || t.next == map.unknownState();
    EXPECT_EQ(static_cast<bool>(t.done), terminal) << "transition " << i;
  }
  EXPECT_GT(truncated, 0) << "the fixture should produce truncated episodes with ε = 1";
}

TEST(Dqn, SameSeedSameWeightsOtherSeedOtherWeights)
{
  const TopoMap map = TopoMap::load(kDir + "tiny.yaml");
  const NavMdp mdp(map);
  auto train = [&](uint64_t seed) {
    DqnAgent agent(mdp, tinyConfig(150), seed);
    Trainer trainer(mdp, agent, seed);
    trainer.run();
    return agent.network().params();
  };
  EXPECT_EQ(train(7), train(7));
  EXPECT_NE(train(7), train(8));
}

TEST(Dqn, ActionHookReplacesEpsilonGreedy)
{
  const TopoMap map = TopoMap::load(kDir + "tiny.yaml");
  const NavMdp mdp(map);
  DqnAgent agent(mdp, tinyConfig(20), 0);
  Trainer trainer(mdp, agent, 0);
  int calls = 0;
  trainer.setActionHook([&](const StepContext& ctx, Rng&, Action& a) {
    ++calls;
    EXPECT_GE(ctx.episode, 1);
    a = Action::Backward;
    return true;
  });
  const TrainingRun r = trainer.run();
  EXPECT_EQ(calls, r.env_steps);
  for (size_t i = 0; i < agent.replay().size(); ++i)
    EXPECT_EQ(agent.replay()[i].action, static_cast<uint8_t>(Action::Backward));
}

TEST(Dqn, HindsightRelabelsWithEveryGoal)
{
  const TopoMap map = TopoMap::load(kDir + "tiny.yaml");
  const NavMdp mdp(map);
  DqnConfig c = tinyConfig(30);
  c.her_goals = -1;
  c.updates_per_step = 0;
  DqnAgent agent(mdp, c, 0);
  Trainer trainer(mdp, agent, 0);
  const TrainingRun r = trainer.run();
  EXPECT_GT(agent.replay().size(), static_cast<size_t>(r.env_steps));
  EXPECT_LE(agent.replay().size(), static_cast<size_t>(r.env_steps * map.numGoals()));
  for (size_t i = 0; i < agent.replay().size(); ++i)
  {
    const Transition& t = agent.replay()[i];
    EXPECT_NE(t.state, t.goal);
    if (t.next == t.goal)
    {
      EXPECT_EQ(t.reward, 100.f);
      EXPECT_TRUE(t.done);
    }
  }
}

TEST(Dqn, ExplorationSkipsActionsSeenToReachUnknown)
{
  // ε = 1 throughout, no learning: every action is exploration. With the option on, each (state, action) that
  // leads to U can end an episode only once (the first time it is tried); without it, the same dead ends are
  // walked into again and again.
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  int dead_ends = 0;
  for (int s = 0; s < mdp.numStates(); ++s)
    if (s != map.unknownState())
      for (int a = 0; a < kNumActions; ++a)
        dead_ends += mdp.transition(s, static_cast<Action>(a)) == map.unknownState();
  auto count_unknown_ends = [&](bool avoid, int64_t& steps) {
    DqnConfig c = tinyConfig(400);
    c.epsilon_min = 1.0;
    c.updates_per_step = 0;
    c.explore_safe = avoid;
    DqnAgent agent(mdp, c, 3);
    Trainer trainer(mdp, agent, 3);
    int ends = 0;
    trainer.setEpisodeCallback([&](const EpisodeRecord& r) { ends += !r.success && r.steps < mdp.maxSteps(); });
    steps = trainer.run().env_steps;
    return ends;
  };
  int64_t steps_avoid = 0, steps_plain = 0;
  const int with = count_unknown_ends(true, steps_avoid);
  const int without = count_unknown_ends(false, steps_plain);
  EXPECT_GT(with, 0);
  EXPECT_LE(with, dead_ends);
  EXPECT_GT(without, 4 * dead_ends) << "plain ε-greedy should keep walking into U";
  EXPECT_GT(steps_avoid, 2 * steps_plain) << "episodes that avoid known dead ends last longer";
}

TEST(Dqn, FastProfileExploresAroundKnownDeadEndsAndThePaperDoesNot)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  EXPECT_TRUE(fastProfile(map).explore_safe);
  EXPECT_FALSE(paperProfile(map).explore_safe);
}

TEST(Dqn, FastReplayHoldsSixtyFourLongEpisodesOnLargeMaps)
{
  for (const char* name : {"house", "hospital", "maze"})
    EXPECT_EQ(fastProfile(TopoMap::load(kMaps + name + ".yaml")).replay_capacity, 200000u) << name;
  // A comb of 150 waypoints, each with a destination on its left: 301 nodes + U, 150 goals.
  std::string yaml = "name: comb\nframe_id: map\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n";
  std::string parent = "Home";
  for (int i = 1; i <= 150; ++i)
  {
    const std::string v = "V" + std::to_string(i), x = std::to_string(i);
    yaml += "  - {name: " + v + ", kind: waypoint, x: " + x + ", y: 0, parent: " + parent + ", branch: forward}\n";
    yaml += "  - {name: D" + x + ", kind: destination, x: " + x + ", y: 1, parent: " + v + ", branch: left}\n";
    parent = v;
  }
  const TopoMap comb = TopoMap::fromYaml(yaml, "comb");
  ASSERT_EQ(comb.numStates(), 302);
  EXPECT_EQ(fastProfile(comb).replay_capacity, 64u * 302u * 151u);
  EXPECT_EQ(paperProfile(comb).replay_capacity, 50000u);
}

TEST(Dqn, PaperProfileSizesFollowTable4)
{
  EXPECT_EQ(paperHiddenSize(TopoMap::load(kMaps + "house.yaml")), 48);
  EXPECT_EQ(paperHiddenSize(TopoMap::load(kMaps + "hospital.yaml")), 128);
  EXPECT_EQ(paperHiddenSize(TopoMap::load(kMaps + "maze.yaml")), 190);
  EXPECT_EQ(paperEpisodes(TopoMap::load(kMaps + "maze.yaml")), 56000);
  const TopoMap tiny = TopoMap::load(kDir + "tiny.yaml");
  EXPECT_EQ(paperHiddenSize(tiny), static_cast<int>(std::ceil(1.5 * (8 + 3))));
  EXPECT_THROW(profileByName("turbo", tiny), ArgumentError);
}

TEST(Dqn, PaperProfileLearnsTheFixture)
{
  const TopoMap map = TopoMap::load(kDir + "tiny.yaml");
  const NavMdp mdp(map);
  const DqnConfig c = paperProfile(map);
  EXPECT_EQ(c.episodes, 2200);
  DqnAgent agent(mdp, c, 0);
  Trainer trainer(mdp, agent, 0);
  trainer.run();
  const EvaluationResult ev = evaluate(mdp, TreeDistances(map), agent.policy());
  EXPECT_EQ(ev.successes, ev.pairs);
}

TEST(Dqn, FastProfileReachesOptimalPathsOnTheHouse)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  const DqnConfig c = fastProfile(map);
  DqnAgent agent(mdp, c, 0);
  Trainer trainer(mdp, agent, 0);
  const TrainingRun r = trainer.run();
  const EvaluationResult ev = evaluate(mdp, TreeDistances(map), agent.policy());
  EXPECT_EQ(ev.optimal, ev.pairs);
  EXPECT_LT(r.episodes, paperEpisodes(map));
  EXPECT_GT(r.converged_episode, 0);
}

TEST(Dqn, SingleGoalNetworkUsesStateOnlyInput)
{
  const TopoMap map = TopoMap::load(kDir + "tiny.yaml");
  const NavMdp mdp(map);
  DqnConfig c = tinyConfig(300);
  c.fixed_goal = map.find("D3");
  DqnAgent agent(mdp, c, 0);
  EXPECT_EQ(agent.network().shape().inputs, map.numStates());
  Trainer trainer(mdp, agent, 0);
  const TrainingRun r = trainer.run();
  for (const EpisodeRecord& e : r.episodes_log)
    EXPECT_EQ(e.goal, map.find("D3"));
}

TEST(Dqn, PeriodicEvaluationAgreesWithTheEvaluator)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  DqnConfig c = paperProfile(map);
  c.episodes = 600;
  c.eval_every = 100;
  DqnAgent agent(mdp, c, 2);
  Trainer trainer(mdp, agent, 2);
  int checked = 0;
  trainer.setEvalCallback([&](const EvalRecord& e, const EvaluationResult& quick) {
    const EvaluationResult full = evaluate(mdp, TreeDistances(map), agent.policy());
    EXPECT_EQ(quick.pairs, full.pairs);
    EXPECT_EQ(quick.successes, full.successes) << "episode " << e.episode;
    EXPECT_EQ(quick.optimal, full.optimal) << "episode " << e.episode;
    for (size_t i = 0; i < full.results.size(); ++i)
    {
      EXPECT_EQ(quick.results[i].start, full.results[i].start);
      EXPECT_EQ(quick.results[i].goal, full.results[i].goal);
      EXPECT_EQ(quick.results[i].success, full.results[i].success);
    }
    ++checked;
  });
  trainer.run();
  EXPECT_EQ(checked, 6);
}
