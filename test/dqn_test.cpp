// The training loop: eq. 5 schedule, done only at goal/U (truncation bootstraps), determinism per seed,
// hooks, hindsight relabelling, and that both profiles actually learn small maps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/return_bound.h"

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

// Trains `agent` from seed 0 and checks that its policy is optimal on every test pair and that the run saw that.
TrainingRun trainExpectingOptimalPaths(const NavMdp& mdp, DqnAgent& agent)
{
  Trainer trainer(mdp, agent, 0);
  const TrainingRun r = trainer.run();
  const EvaluationResult ev = evaluate(mdp, ShortestPaths(mdp.map()), agent.policy());
  EXPECT_EQ(ev.optimal, ev.pairs);
  EXPECT_GT(r.converged_episode, 0);
  return r;
}
// The fast profile with `--<option> 1`. Checks that the description names the option (",option_key:1") and that
// the profile's own does not, so that configurations without it are described as before it existed.
DqnConfig fastWithFlagOn(const TopoMap& map, const std::string& option)
{
  std::string key = option;
  std::replace(key.begin(), key.end(), '-', '_');
  const DqnConfig c = resolveConfig("fast", map, { { option, "1" } });
  EXPECT_NE(describeConfig(c).find("," + key + ":1"), std::string::npos) << describeConfig(c);
  EXPECT_EQ(describeConfig(resolveConfig("fast", map)).find(key), std::string::npos) << key;
  return c;
}

struct WalkStep
{
  int state, action, next;
};

// 60 random walks that avoid U (an action hook) on the house, learning off, every goal relabelled, the return bound
// on (with or without shortcuts). After each episode the replay must hold its moves in order, each with its own
// goal first and then every other goal; `check` gets the episode's walk, the move, the goal and the stored horizon.
void walkTheHouseWithTheReturnBound(bool shortcuts,
                                    const std::function<void(const std::vector<WalkStep>&, size_t, int, int)>& check,
                                    const std::string& map_file = "house.yaml")
{
  const TopoMap map = TopoMap::load(kMaps + map_file);
  DqnConfig c = tinyConfig(1);
  const NavMdp mdp(map, Rewards(), c.gamma);
  c.updates_per_step = 0;
  c.her_goals = -1;
  c.markov_rewards = true;
  c.return_bound = true;
  c.bound_shortcuts = shortcuts;
  c.replay_capacity = 1 << 20;
  DqnAgent agent(mdp, c, 2);
  Trainer trainer(mdp, agent, 2);
  std::vector<WalkStep> walk;
  trainer.setActionHook([&](const StepContext& ctx, Rng& rng, Action& a) {
    do
      a = static_cast<Action>(rng.below(kNumActions));
    while (mdp.transition(ctx.state, a) == map.unknownState());
    walk.push_back({ ctx.state, static_cast<int>(a), mdp.transition(ctx.state, a) });
    return true;
  });
  size_t offset = 0;
  for (int e = 0; e < 60; ++e)
  {
    walk.clear();
    const EpisodeRecord rec = trainer.runEpisode();
    ASSERT_EQ(static_cast<int>(walk.size()), rec.steps);
    for (size_t t = 0; t < walk.size(); ++t)
    {
      std::vector<int> goals = { rec.goal };
      for (int g : map.goals())
        if (g != rec.goal && g != walk[t].state)
          goals.push_back(g);
      for (int g : goals)
      {
        ASSERT_LT(offset, agent.replay().size());
        const Transition& x = agent.replay()[offset++];
        ASSERT_EQ(x.state, walk[t].state);
        ASSERT_EQ(x.goal, g);
        ASSERT_EQ(x.next, walk[t].next);
        check(walk, t, g, x.horizon);
      }
    }
  }
  EXPECT_EQ(offset, agent.replay().size());
}

// The cheapest way from every state to goal g through the moves the walk made after move t, each costing cost(move)
// (Bellman-Ford over those moves); -1 where none reaches g.
std::vector<int> costsThroughLaterMoves(const std::vector<WalkStep>& walk, size_t t, int g, int num_states,
                                        const std::function<int(const WalkStep&)>& cost)
{
  std::vector<int> dist(static_cast<size_t>(num_states), -1);
  dist[static_cast<size_t>(g)] = 0;
  for (bool changed = true; changed;)
  {
    changed = false;
    for (size_t k = t + 1; k < walk.size(); ++k)
    {
      const int d = dist[static_cast<size_t>(walk[k].next)];
      int& from = dist[static_cast<size_t>(walk[k].state)];
      if (d >= 0 && (from < 0 || d + cost(walk[k]) < from))
      {
        from = d + cost(walk[k]);
        changed = true;
      }
    }
  }
  return dist;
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

TEST(Dqn, MarkovRewardsStoreTheStepRewardWhereTheEpisodePaidTheRevisitPenalty)
{
  // ε = 1 with safe exploration: long random walks that go back up the tree, so episodes pay revisit penalties.
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  auto run = [&](bool markov, int& revisit_rewards, double& episode_reward) {
    DqnConfig c = tinyConfig(200);
    c.epsilon_min = 1.0;
    c.updates_per_step = 0;
    c.exploration.insert("explore_safe");
    c.her_goals = -1;
    c.markov_rewards = markov;
    DqnAgent agent(mdp, c, 4);
    Trainer trainer(mdp, agent, 4);
    episode_reward = 0.0;
    trainer.setEpisodeCallback([&](const EpisodeRecord& r) { episode_reward += r.reward; });
    trainer.run();
    revisit_rewards = 0;
    for (size_t i = 0; i < agent.replay().size(); ++i)
    {
      const Transition& t = agent.replay()[i];
      revisit_rewards += t.reward == static_cast<float>(mdp.rewards().revisit);
      if (!t.done)
      {
        EXPECT_TRUE(t.reward == -1.f || t.reward == -10.f);
      }
    }
  };
  int with_penalty = 0, markov = 0;
  double reward_with = 0.0, reward_markov = 0.0;
  run(false, with_penalty, reward_with);
  run(true, markov, reward_markov);
  EXPECT_GT(with_penalty, 100) << "the walks should revisit nodes";
  EXPECT_EQ(markov, 0);
  EXPECT_EQ(reward_markov, reward_with) << "the episodes themselves (and their eq. 8 rewards) are unchanged";
}

TEST(Dqn, DeadEndReplayDrawsFromEveryMoveSeenToReachUnknown)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  auto run = [&](int dead_end_samples, size_t& dead_ends, size_t& seen) {
    DqnConfig c = tinyConfig(150);
    c.epsilon_min = 1.0;
    c.her_goals = -1;
    c.replay_capacity = 64;  // far fewer than the run stores: old dead ends leave the buffer
    c.dead_end_samples = dead_end_samples;
    DqnAgent agent(mdp, c, 6);
    Trainer trainer(mdp, agent, 6);
    std::vector<char> into_u(static_cast<size_t>(kNumActions * mdp.numStates()), 0);
    trainer.setActionHook([&](const StepContext& ctx, Rng& rng, Action& a) {
      a = static_cast<Action>(rng.below(kNumActions));
      if (mdp.transition(ctx.state, a) == map.unknownState())
        into_u[static_cast<size_t>(kNumActions * ctx.state + static_cast<int>(a))] = 1;
      return true;
    });
    trainer.run();
    seen = 0;
    for (char f : into_u)
      seen += f;
    dead_ends = agent.deadEnds();
    for (int s = 0; s < mdp.numStates(); ++s)
      for (int a = 0; a < kNumActions; ++a)
        EXPECT_EQ(agent.knownDeadEnds(s)[a] != 0, into_u[static_cast<size_t>(kNumActions * s + a)] != 0);
    return agent.network().params();
  };
  size_t dead_ends = 0, seen = 0;
  const auto with = run(8, dead_ends, seen);
  EXPECT_GT(seen, 10u);
  EXPECT_EQ(dead_ends, seen);
  EXPECT_NE(with, run(0, dead_ends, seen)) << "the dead-end samples change the updates";
  EXPECT_EQ(with, run(8, dead_ends, seen)) << "and are drawn from the seeded stream";
}

TEST(Dqn, LearningRateDecaysOnceEpsilonHasReachedItsMinimum)
{
  const TopoMap map = TopoMap::load(kDir + "tiny.yaml");
  const NavMdp mdp(map);
  DqnConfig c = tinyConfig(31);
  c.epsilon_decay_episodes = 10;
  c.lr_decay_episodes = 10;
  DqnAgent agent(mdp, c, 0);
  Trainer trainer(mdp, agent, 0);
  std::vector<double> lr;
  trainer.setEpisodeCallback([&](const EpisodeRecord&) { lr.push_back(agent.learningRate()); });
  trainer.run();
  ASSERT_EQ(lr.size(), 31u);
  EXPECT_DOUBLE_EQ(lr[9], c.adam.learning_rate);        // episode 10: ε reaches its minimum
  EXPECT_DOUBLE_EQ(lr[19], c.adam.learning_rate / 2);   // episode 20
  EXPECT_DOUBLE_EQ(lr[30], c.adam.learning_rate / 3.1); // episode 31
}

TEST(Dqn, ReturnBoundHorizonsAreTheStepsTheEpisodeTookToEachGoal)
{
  // A move's horizon for goal g is the number of steps to the walk's first arrival at g (0: never).
  int long_horizons = 0;
  walkTheHouseWithTheReturnBound(false, [&](const std::vector<WalkStep>& walk, size_t t, int g, int horizon) {
    int want = 0;
    for (size_t k = t; k < walk.size() && want == 0; ++k)
      if (walk[k].next == g)
        want = static_cast<int>(k - t + 1);
    EXPECT_EQ(horizon, want) << "step " << t << " goal " << g;
    long_horizons += want >= 2;
  });
  EXPECT_GT(long_horizons, 50) << "the walks should reach goals several steps on";
}

TEST(Dqn, ShortcutHorizonsAreTheFewestStepsThroughTheEpisodesLaterMoves)
{
  // With shortcuts, a move's horizon for goal g is 1 + the fewest steps from its s' to g using only moves the
  // episode made after it (Bellman-Ford over those moves here), 0 if none reaches g. On the house, a tree, that is
  // 1 + the tree distance from s' whenever the walk reached g later.
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const ShortestPaths tree(map);
  int shortened = 0;
  walkTheHouseWithTheReturnBound(true, [&](const std::vector<WalkStep>& walk, size_t t, int g, int horizon) {
    const int via = costsThroughLaterMoves(walk, t, g, map.numStates(), [](const WalkStep&) { return 1; })
        [static_cast<size_t>(walk[t].next)];
    const int want = via < 0 ? 0 : via + 1;
    int walked = 0;  // the steps the walk itself took
    for (size_t k = t; k < walk.size() && walked == 0; ++k)
      if (walk[k].next == g)
        walked = static_cast<int>(k - t + 1);
    EXPECT_EQ(horizon, want) << "step " << t << " goal " << g;
    if (want > 0)
    {
      EXPECT_EQ(horizon, 1 + tree.distance(walk[t].next, g)) << "on a tree the shortcut is the shortest way";
    }
    EXPECT_EQ(want == 0, walked == 0);
    shortened += want < walked;
  });
  EXPECT_GT(shortened, 50) << "the walks should come back to states, so shortcuts should exist";

  const NavMdp mdp(map);
  DqnConfig bad = tinyConfig(1);
  bad.markov_rewards = true;
  bad.bound_shortcuts = true;
  try
  {
    DqnAgent refused(mdp, bad, 0);
    ADD_FAILURE() << "shortcuts without the return bound were accepted";
  }
  catch (const ArgumentError& e)
  {
    EXPECT_NE(std::string(e.what()).find("--return-bound"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fastWithFlagOn(map, "bound-shortcuts").bound_shortcuts);
}

TEST(Dqn, GraphHorizonsAreTheWalksLengthRoundedUpAndBoundItsReturn)
{
  // On a graph map a horizon counts length: kMetricHorizonUnits per mean edge, each move's duration rounded up,
  // to the walk's first arrival at g (without shortcuts) or along the shortest way through the walk's later moves
  // (with them; Bellman-Ford over those moves here). Its bound is at most the return the walk really got there,
  // and within the rounding of it.
  const TopoMap map = TopoMap::load(kMaps + "house_loop.yaml");
  const DqnConfig c = tinyConfig(1);
  const NavMdp mdp(map, Rewards(), c.gamma);
  ASSERT_TRUE(mdp.metric());
  const ReturnBound bound(mdp, c.gamma);
  auto units = [&](const WalkStep& m) {
    return static_cast<int>(std::ceil(mdp.duration(m.state, static_cast<Action>(m.action)) * kMetricHorizonUnits));
  };
  for (bool shortcuts : { false, true })
  {
    int checked = 0, shortened = 0;
    walkTheHouseWithTheReturnBound(
        shortcuts,
        [&](const std::vector<WalkStep>& walk, size_t t, int g, int horizon) {
          int walked = 0;  // units and return of the walk itself to its first arrival at g
          double ret = 0.0, disc = 1.0;
          size_t k = t;
          for (; k < walk.size(); ++k)
          {
            const Action a = static_cast<Action>(walk[k].action);
            walked += units(walk[k]);
            ret += disc * (walk[k].next == g ? mdp.goalReward(walk[k].state, a) : mdp.stepReward(walk[k].state, a, false));
            disc *= mdp.discount(walk[k].state, a);
            if (walk[k].next == g)
              break;
          }
          if (k == walk.size())
            walked = 0;
          int want = walked;
          if (shortcuts)
          {
            const int via =
                costsThroughLaterMoves(walk, t, g, map.numStates(), units)[static_cast<size_t>(walk[t].next)];
            want = via < 0 ? 0 : via + units(walk[t]);
            shortened += want < walked;
          }
          EXPECT_EQ(horizon, want) << "step " << t << " goal " << g;
          if (horizon > 0 && want == walked)
          {
            EXPECT_LE(bound.bound(static_cast<size_t>(horizon)), ret + 1e-4) << "step " << t << " goal " << g;
            // Rounding each move up by under 1/units of a mean edge costs at most that times the return's slope.
            const Rewards& R = mdp.rewards();
            const double slope = -std::log(c.gamma) * (R.goal - R.step / (1.0 - c.gamma));
            const double rounding = static_cast<double>(k - t + 1) / kMetricHorizonUnits * slope;
            EXPECT_GE(bound.bound(static_cast<size_t>(horizon)), ret - rounding - 1e-4) << "step " << t << " goal " << g;
            ++checked;
          }
        },
        "house_loop.yaml");
    EXPECT_GT(checked, 50);
    if (shortcuts)
    {
      EXPECT_GT(shortened, 20) << "the walks should come back round the loop, so shortcuts should exist";
    }
  }
}

TEST(Dqn, ReturnBoundNeedsMarkovRewardsAndLearnsTheHouse)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  DqnConfig c = fastWithFlagOn(map, "return-bound");
  EXPECT_TRUE(c.return_bound);
  try
  {
    DqnAgent bad(mdp, c, 0);
    ADD_FAILURE() << "a return bound without markov rewards was accepted";
  }
  catch (const ArgumentError& e)
  {
    EXPECT_NE(std::string(e.what()).find("--markov-rewards"), std::string::npos) << e.what();
  }
  c.markov_rewards = true;
  DqnAgent agent(mdp, c, 0);
  trainExpectingOptimalPaths(mdp, agent);
}

TEST(Dqn, ScaleOptionsAreEntriesOfTheOptionTable)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const DqnConfig plain = resolveConfig("fast", map);
  EXPECT_FALSE(plain.markov_rewards);
  EXPECT_EQ(plain.dead_end_samples, 0);
  EXPECT_EQ(plain.lr_decay_episodes, 0);
  // Off, they leave the description (and so the model files) as it was before they existed.
  for (const char* key : { "markov_rewards", "dead_end_samples", "lr_decay_episodes" })
    EXPECT_EQ(describeConfig(plain).find(key), std::string::npos) << key;

  const DqnConfig c = resolveConfig("fast", map,
                                    { { "markov-rewards", "1" },
                                      { "dead-end-samples", "8" },
                                      { "lr-decay-episodes", "1000" } });
  EXPECT_TRUE(c.markov_rewards);
  EXPECT_EQ(c.dead_end_samples, 8);
  EXPECT_EQ(c.lr_decay_episodes, 1000);
  EXPECT_NE(describeConfig(c).find(",markov_rewards:1,dead_end_samples:8,lr_decay_episodes:1000"),
            std::string::npos)
      << describeConfig(c);
  for (const char* name : { "markov-rewards", "dead-end-samples", "lr-decay-episodes" })
  {
    bool listed = false;
    for (const ConfigOption& o : configOptions())
      listed = listed || std::string(o.name) == name;
    EXPECT_TRUE(listed) << name;
  }

  const std::vector<std::pair<std::string, std::string>> bad_values = {
    { "dead-end-samples", "-3" }, { "markov-rewards", "2" }, { "markov-rewards", "yes" }, { "lr-decay-episodes", "-1" }
  };
  for (const auto& bad : bad_values)
  {
    try
    {
      resolveConfig("fast", map, { bad });
      ADD_FAILURE() << bad.first << " " << bad.second << " was accepted";
    }
    catch (const ArgumentError& e)
    {
      EXPECT_NE(std::string(e.what()).find("--" + bad.first), std::string::npos) << e.what();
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
    if (avoid)
      c.exploration.insert("explore_safe");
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

TEST(Dqn, EpisodesTowardsAGoalNoMoveHasReachedExploreThroughout)
{
  // Before each episode, the goals some stored move has reached (s' = g; no relabelling, nothing forgotten). An
  // episode for any other goal must run with ε = 1 and take only random actions; the others follow the schedule.
  const TopoMap map = TopoMap::load(kMaps + "hospital.yaml");
  const NavMdp mdp(map);
  DqnConfig c = tinyConfig(300);
  c.epsilon_decay_episodes = 20;
  c.epsilon_min = 0.05;
  c.updates_per_step = 0;
  c.exploration.insert("explore_safe");
  c.exploration.insert("explore_unreached");
  c.replay_capacity = 1 << 20;
  DqnAgent agent(mdp, c, 1);
  Trainer trainer(mdp, agent, 1);
  std::set<int> reached;
  size_t scanned = 0;
  int unreached_episodes = 0, scheduled_episodes = 0;
  for (int e = 0; e < c.episodes; ++e)
  {
    const double scheduled = trainer.epsilon();
    const EpisodeRecord rec = trainer.runEpisode();
    if (reached.count(rec.goal))
    {
      EXPECT_EQ(rec.epsilon, scheduled) << "episode " << rec.episode;
      ++scheduled_episodes;
    }
    else
    {
      EXPECT_EQ(rec.epsilon, 1.0) << "episode " << rec.episode;
      EXPECT_EQ(rec.random_steps, rec.steps) << "episode " << rec.episode;
      ++unreached_episodes;
    }
    for (; scanned < agent.replay().size(); ++scanned)
      if (map.goalIndex(agent.replay()[scanned].next) >= 0)
        reached.insert(agent.replay()[scanned].next);
  }
  EXPECT_GT(unreached_episodes, 0);
  EXPECT_GT(scheduled_episodes, 150);
  EXPECT_LT(trainer.epsilon(), 0.1) << "the schedule itself went on";
  EXPECT_EQ(trainer.goalsReached(), static_cast<int>(reached.size()));

  EXPECT_TRUE(fastWithFlagOn(map, "explore-unreached").explores("explore_unreached"));
}

TEST(Dqn, BrokenLoopsLeaveAGreedyMoveKnownToLeadBackOnlyWhenEveryMoveIsKnownTo)
{
  // Greedy walks (ε = 1e-9) of an untrained network, learning off: its argmax sends walks back and forth. The
  // replay holds every move in order (no relabelling, no bound), so the test rebuilds what the trainer knew before
  // each move: where each (s, a) led when the run made it, and what this walk had visited.
  const TopoMap map = TopoMap::load(kMaps + "hospital.yaml");
  const NavMdp mdp(map);
  const int u = map.unknownState();
  int revisits[2] = { 0, 0 };  // moves into a state the walk had visited
  for (bool on : { false, true })
  {
    DqnConfig c = tinyConfig(60);
    c.updates_per_step = 0;
    c.epsilon_initial = c.epsilon_min = 1e-9;  // greedy: the schedule needs ε > 0
    c.her_goals = 0;
    c.replay_capacity = 1 << 20;
    if (on)
      c.exploration.insert("break_loops");
    DqnAgent agent(mdp, c, 4);
    Trainer trainer(mdp, agent, 4);
    std::vector<int> seen(static_cast<size_t>(mdp.numStates()) * kNumActions, -1);
    size_t scanned = 0;
    int broken = 0, kept = 0;
    for (int e = 0; e < c.episodes; ++e)
    {
      const EpisodeRecord rec = trainer.runEpisode();
      std::set<int> visited{ rec.start };
      for (; scanned < agent.replay().size(); ++scanned)
      {
        const Transition& t = agent.replay()[scanned];
        auto closes = [&](int a) {
          const int n = seen[static_cast<size_t>(t.state) * kNumActions + static_cast<size_t>(a)];
          return n >= 0 && (n == u || visited.count(n) > 0);
        };
        const bool greedy_closes = closes(static_cast<int>(agent.greedy(t.state, t.goal)));
        if (on && closes(t.action))
        {
          for (int a = 0; a < kNumActions; ++a)
            EXPECT_TRUE(closes(a)) << "episode " << rec.episode << ": move " << a << " from " << t.state
                                   << " was open but the walk took " << int(t.action);
          ++kept;
        }
        if (on && greedy_closes && !closes(t.action))
        {
          float q[kNumActions];  // it gave way to the best-valued move that stays open
          agent.qValues(t.state, t.goal, q);
          for (int a = 0; a < kNumActions; ++a)
          {
            if (!closes(a))
            {
              EXPECT_LE(q[a], q[t.action]) << "episode " << rec.episode << ": move " << a << " from " << t.state;
            }
          }
          ++broken;
        }
        if (!on)
        {
          EXPECT_EQ(t.action, static_cast<uint8_t>(agent.greedy(t.state, t.goal)));
        }
        seen[static_cast<size_t>(t.state) * kNumActions + t.action] = t.next;
        revisits[on] += visited.count(t.next) > 0;
        visited.insert(t.next);
      }
    }
    if (on)
    {
      EXPECT_GT(broken, 20) << "the untrained argmax closed loops that had a way out";
      EXPECT_GT(kept, 0) << "and walks met states where every move leads back";
    }
  }
  // Plain greedy swings between two states until truncation; broken loops walk on to new states.
  EXPECT_GT(revisits[0], 300);
  EXPECT_LT(revisits[1], revisits[0] / 4) << revisits[1] << " of " << revisits[0];
  EXPECT_TRUE(fastWithFlagOn(map, "break-loops").explores("break_loops"));
}

TEST(Dqn, FastProfileExploresAroundKnownDeadEndsAndThePaperDoesNot)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  EXPECT_TRUE(fastProfile(map).explores("explore_safe"));
  EXPECT_FALSE(paperProfile(map).explores("explore_safe"));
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
  // Its paper-derived episode count (about 300 000 episodes) is capped, and ε's schedule with it; the paper's maze is not.
  EXPECT_GT(paperEpisodes(comb), 4 * 15000);  // fast.yaml: episodes at most 15 000
  EXPECT_EQ(fastProfile(comb).episodes, 30000);  // fast_large.yaml: at least 30 000
  EXPECT_EQ(fastProfile(comb).epsilon_decay_episodes, 15000 / 10);
  // An explicit --episodes of the large cap trains as the profile does (same ε schedule).
  EXPECT_EQ(describeConfig(resolveConfig("fast", comb, { { "episodes", "30000" } })),
            describeConfig(fastProfile(comb)));
  EXPECT_EQ(fastProfile(TopoMap::load(kMaps + "maze.yaml")).episodes, 14000);
  // Its 302 states get the large-map options; every shipped map keeps the profile as it was.
  const DqnConfig large = fastProfile(comb);
  EXPECT_TRUE(large.markov_rewards && large.return_bound && large.bound_shortcuts &&
              large.explores("explore_unreached") && large.explores("break_loops"));
  EXPECT_EQ(large.dead_end_samples, 8);
  EXPECT_EQ(large.hidden, 256);
  EXPECT_EQ(large.gamma, 0.98);
  EXPECT_EQ(large.lr_decay_episodes, 1000);
  for (const char* name : { "house", "house_obstacle", "hospital", "hospital_blocked", "hospital_wing", "maze" })
  {
    const TopoMap shipped = TopoMap::load(kMaps + name + ".yaml");
    const DqnConfig c = fastProfile(shipped);
    EXPECT_LT(shipped.numStates(), 200) << name;  // fast.yaml: large-maps from 200 states
    EXPECT_FALSE(c.markov_rewards || c.return_bound || c.bound_shortcuts || c.explores("explore_unreached") ||
                 c.explores("break_loops") || c.dead_end_samples != 0 || c.lr_decay_episodes != 0)
        << name;
    EXPECT_EQ(c.hidden, paperHiddenSize(shipped)) << name;
  }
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
  const EvaluationResult ev = evaluate(mdp, ShortestPaths(map), agent.policy());
  EXPECT_EQ(ev.successes, ev.pairs);
}

TEST(Dqn, FastProfileReachesOptimalPathsOnTheHouse)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  const DqnConfig c = fastProfile(map);
  DqnAgent agent(mdp, c, 0);
  EXPECT_LT(trainExpectingOptimalPaths(mdp, agent).episodes, paperEpisodes(map));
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
    const EvaluationResult full = evaluate(mdp, ShortestPaths(map), agent.policy());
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

TEST(Dqn, AStopDuringAnEvaluationCutsItAndIsNotRecorded)
{
  // The stop condition is polled at every greedy step of a test evaluation, not only after episodes: a cancel is
  // honoured within one rollout step however large the map (docs/ros_api.md, "Bounded work").
  const TopoMap map = TopoMap::load(kMaps + "hospital.yaml");
  DqnConfig c = resolveConfig("fast", map);
  c.eval_every = 1;
  c.stop_when_optimal = false;
  const NavMdp mdp(map, Rewards(), c.gamma);
  DqnAgent agent(mdp, c, 0);
  Trainer trainer(mdp, agent, 0);
  int polls = 0, evals = 0;
  bool in_eval = false;
  trainer.setEpisodeCallback([&](const EpisodeRecord&) { in_eval = true; });  // the evaluation follows the episode
  trainer.setEvalCallback([&](const EvalRecord&, const EvaluationResult&) { ++evals; });
  trainer.setStopCondition([&]() { return in_eval && ++polls > 5; });  // five greedy steps into the first evaluation
  const TrainingRun run = trainer.run();
  EXPECT_TRUE(run.stopped);
  EXPECT_EQ(run.episodes, 1);
  EXPECT_TRUE(run.evals.empty());
  EXPECT_EQ(evals, 0);
  EXPECT_EQ(polls, 6) << "the evaluation went on after the stop";
}
