// The replay sampler (replay_sampler.h): dead-end memory, plain batches, batches with dead-end samples.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "lifelong_nav/replay_sampler.h"

using namespace lifelong_nav;

namespace
{
const std::string kMaps = std::string(LN_SOURCE_DIR) + "/maps/";

// Every (state, action) of `mdp` that leads to U, as kNumActions · s + a.
std::vector<uint32_t> movesIntoUnknown(const NavMdp& mdp)
{
  std::vector<uint32_t> out;
  for (int s = 0; s < mdp.numStates(); ++s)
    if (s != mdp.map().unknownState())
      for (int a = 0; a < kNumActions; ++a)
        if (mdp.transition(s, static_cast<Action>(a)) == mdp.map().unknownState())
          out.push_back(static_cast<uint32_t>(kNumActions * s + a));
  return out;
}

Transition move(const NavMdp& mdp, uint32_t key, int goal)
{
  Transition t;
  t.state = static_cast<int32_t>(key / kNumActions);
  t.action = static_cast<uint8_t>(key % kNumActions);
  t.next = mdp.transition(t.state, static_cast<Action>(t.action));
  t.goal = goal;
  return t;
}
}  // namespace

TEST(ReplaySampler, DeadEndMemoryKeepsEachMoveIntoUnknownOnceInTheOrderFirstSeen)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  const std::vector<uint32_t> into_u = movesIntoUnknown(mdp);
  ASSERT_GE(into_u.size(), 3u);
  DeadEndMemory memory(mdp);
  const int goal = map.goals()[0];
  memory.note(move(mdp, into_u[2], goal));
  memory.note(move(mdp, into_u[0], goal));
  memory.note(move(mdp, into_u[2], goal));  // again: kept once
  Transition inside = move(mdp, into_u[1], goal);
  inside.next = map.find("Home");  // a move that does not reach U is not noted
  memory.note(inside);
  ASSERT_EQ(memory.size(), 2u);
  EXPECT_EQ(memory.at(0), into_u[2]);
  EXPECT_EQ(memory.at(1), into_u[0]);
  const int s = static_cast<int>(into_u[2] / kNumActions);
  for (int a = 0; a < kNumActions; ++a)
    EXPECT_EQ(memory.known(s)[a] != 0, static_cast<uint32_t>(kNumActions * s + a) == into_u[2] ||
                                           static_cast<uint32_t>(kNumActions * s + a) == into_u[0]);
}

TEST(ReplaySampler, PlainBatchesDrawStoredTransitionsUniformly)
{
  ReplaySampler sampler(16);
  for (int i = 0; i < 4; ++i)
  {
    Transition t;
    t.state = i;
    sampler.add(t);
  }
  Rng rng(1);
  std::vector<Transition> batch;
  std::vector<int> count(4, 0);
  for (int k = 0; k < 1000; ++k)
  {
    sampler.sample(rng, 8, batch);
    ASSERT_EQ(batch.size(), 8u);
    for (const Transition& t : batch)
      ++count[static_cast<size_t>(t.state)];
  }
  for (int c : count)
    EXPECT_NEAR(c, 2000, 200);
}

TEST(ReplaySampler, DeadEndSamplesFillTheEndOfEveryBatchOnceOneIsKnown)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  const std::vector<uint32_t> into_u = movesIntoUnknown(mdp);
  DeadEndMemory memory(mdp);
  DqnConfig c;
  c.replay_capacity = 64;
  c.dead_end_samples = 3;
  const auto sampler = makeReplaySampler(c, mdp, memory);
  Transition plain;
  plain.state = map.find("Home");
  plain.next = plain.state;
  plain.goal = map.goals()[0];
  plain.reward = 7.f;  // recognisable
  sampler->add(plain);
  Rng rng(2);
  std::vector<Transition> batch;
  sampler->sample(rng, 8, batch);
  for (const Transition& t : batch)
    EXPECT_EQ(t.reward, 7.f) << "no dead end known yet: a plain batch";
  for (uint32_t key : into_u)
    memory.note(move(mdp, key, map.goals()[0]));
  std::set<uint32_t> drawn;
  for (int k = 0; k < 400; ++k)
  {
    sampler->sample(rng, 8, batch);
    for (size_t b = 0; b < batch.size(); ++b)
    {
      const Transition& t = batch[b];
      if (b < 5)
      {
        EXPECT_EQ(t.reward, 7.f);
        continue;
      }
      EXPECT_EQ(t.next, map.unknownState());
      EXPECT_EQ(t.done, 1);
      EXPECT_EQ(t.reward, static_cast<float>(mdp.rewards().unknown));
      EXPECT_GE(map.goalIndex(t.goal), 0);
      EXPECT_NE(t.goal, t.state) << "a goal other than the state's own";
      drawn.insert(static_cast<uint32_t>(kNumActions * t.state + t.action));
    }
  }
  EXPECT_EQ(drawn.size(), into_u.size()) << "every known dead end is drawn";
}
