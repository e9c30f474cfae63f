// The target rules (target_rule.h) and the return bound's two halves (return_bound.h).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "lifelong_nav/return_bound.h"
#include "lifelong_nav/target_rule.h"

using namespace lifelong_nav;

namespace
{
const std::string kMaps = std::string(LN_SOURCE_DIR) + "/maps/";

Mlp network(uint64_t seed)
{
  MlpShape shape;
  shape.inputs = 6;
  shape.hidden = 8;
  shape.outputs = kNumActions;
  Mlp m(shape);
  Rng rng(seed);
  m.initialize(rng);
  return m;
}

// Q of `net` for the samples with inputs hot0/hot1.
std::vector<float> q(Mlp& net, const std::vector<int>& hot0, const std::vector<int>& hot1)
{
  std::vector<float> out(static_cast<size_t>(kNumActions) * hot0.size());
  net.forward(hot0.data(), hot1.data(), static_cast<int>(hot0.size()), out.data());
  return out;
}

const std::vector<int> kHot0 = { 0, 1, 2 }, kHot1 = { 3, 4, 5 };
}  // namespace

TEST(TargetRule, OnlineBootstrapTakesTheOnlineMax)
{
  Mlp online = network(1);
  DqnConfig c;
  const auto rule = makeTargetRule(c, online);
  ASSERT_TRUE(rule->usesOnlineNext());
  const std::vector<float> oq = q(online, kHot0, kHot1);
  std::vector<float> v(3);
  rule->values(oq.data(), kHot0.data(), kHot1.data(), 3, v.data());
  for (size_t k = 0; k < 3; ++k)
    EXPECT_EQ(v[k], maxValue(&oq[kNumActions * k]));
}

TEST(TargetRule, TargetNetworkFollowsTheOnlineWeightsOnlyAtItsPeriod)
{
  Mlp online = network(1);
  DqnConfig c;
  c.target_update_period = 3;
  const auto rule = makeTargetRule(c, online);
  ASSERT_FALSE(rule->usesOnlineNext());
  const std::vector<float> before = q(online, kHot0, kHot1);
  online = network(2);  // training moved the online network
  const std::vector<float> after = q(online, kHot0, kHot1);
  std::vector<float> v(3);
  for (int64_t u = 1; u <= 3; ++u)
  {
    rule->values(nullptr, kHot0.data(), kHot1.data(), 3, v.data());
    for (size_t k = 0; k < 3; ++k)
      EXPECT_EQ(v[k], maxValue(&before[kNumActions * k])) << "update " << u;
    rule->afterUpdate(online, u);
  }
  rule->values(nullptr, kHot0.data(), kHot1.data(), 3, v.data());
  for (size_t k = 0; k < 3; ++k)
    EXPECT_EQ(v[k], maxValue(&after[kNumActions * k])) << "copied at update 3";
}

TEST(TargetRule, DoubleDqnValuesTheOnlineArgmaxWithTheTargetNetwork)
{
  Mlp online = network(1);
  DqnConfig c;
  c.target_update_period = 100;
  c.double_dqn = true;
  const auto rule = makeTargetRule(c, online);
  ASSERT_TRUE(rule->usesOnlineNext());
  Mlp target = online;
  online = network(3);
  const std::vector<float> oq = q(online, kHot0, kHot1), tq = q(target, kHot0, kHot1);
  std::vector<float> v(3);
  rule->values(oq.data(), kHot0.data(), kHot1.data(), 3, v.data());
  for (size_t k = 0; k < 3; ++k)
  {
    int a = 0;
    for (int b = 1; b < kNumActions; ++b)
      if (oq[kNumActions * k + b] > oq[kNumActions * k + a])
        a = b;
    EXPECT_EQ(v[k], tq[kNumActions * k + a]);
  }
}

TEST(TargetRule, EveryMoveIsDiscountedByGamma)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  DqnConfig c;
  c.gamma = 0.98;
  Transition t;
  EXPECT_EQ(bootstrapDiscount(mdp, c, t), 0.98f);
}

TEST(ReturnBound, RaisesTheTargetToTheReturnOfTheWalkFromTwoStepsOn)
{
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  const ReturnBound bound(mdp, 0.9);
  const Rewards& R = mdp.rewards();
  EXPECT_FLOAT_EQ(bound.bound(1), static_cast<float>(R.goal));
  EXPECT_FLOAT_EQ(bound.bound(3), static_cast<float>(R.step + 0.9 * (R.step + 0.9 * R.goal)));
  float y = -50.f;
  bound.apply(0, y);  // never reached
  EXPECT_EQ(y, -50.f);
  bound.apply(1, y);  // the move into the goal: its own reward already is the target
  EXPECT_EQ(y, -50.f);
  bound.apply(3, y);
  EXPECT_EQ(y, bound.bound(3));
  y = 99.f;
  bound.apply(3, y);
  EXPECT_EQ(y, 99.f) << "a target above the bound stays";
  y = -1000.f;
  bound.apply(65535, y);  // beyond the step limit: the bound of the longest walk
  EXPECT_EQ(y, bound.bound(static_cast<size_t>(mdp.maxSteps())));
}

TEST(ReturnBound, WalkHorizonsCutTheWalksLoopsWithShortcuts)
{
  // Home → v → Home → v → g: g is reached by the last move, 4 moves after the first; the shortcut from the first
  // move's s′ (v) to g is the last move, so with shortcuts the first move's horizon is 2.
  const TopoMap map = TopoMap::load(kMaps + "house.yaml");
  const NavMdp mdp(map);
  const int home = map.find("Home"), unknown = map.unknownState();
  int a_out = -1, a_goal = -1, v = -1, g = -1;
  for (int a = 0; a < kNumActions && g < 0; ++a)
  {
    const int n = mdp.transition(home, static_cast<Action>(a));
    if (n == unknown || map.goalIndex(n) >= 0)
      continue;
    for (int b = 0; b < kNumActions; ++b)
      if (map.goalIndex(mdp.transition(n, static_cast<Action>(b))) >= 0)
      {
        a_out = a, v = n, a_goal = b, g = mdp.transition(n, static_cast<Action>(b));
        break;
      }
  }
  ASSERT_GE(g, 0) << "a destination two moves from Home";
  auto mv = [&](int s, int a) {
    Transition t;
    t.state = s;
    t.action = static_cast<uint8_t>(a);
    t.next = mdp.transition(s, static_cast<Action>(a));
    t.goal = g;
    return t;
  };
  const std::vector<Transition> walk = { mv(home, a_out), mv(v, static_cast<int>(Action::Backward)), mv(home, a_out),
                                         mv(v, a_goal) };
  ASSERT_EQ(walk[1].next, home);
  WalkHorizons plain(mdp, false), shortcuts(mdp, true);
  plain.compute(walk);
  shortcuts.compute(walk);
  const std::vector<int> want_plain = { 4, 3, 2, 1 }, want_short = { 2, 3, 2, 1 };
  for (size_t t = 0; t < walk.size(); ++t)
  {
    EXPECT_EQ(plain.of(t, g), want_plain[t]) << t;
    EXPECT_EQ(shortcuts.of(t, g), want_short[t]) << t;
    EXPECT_EQ(plain.of(t, home), 0) << "Home is no goal";
  }
  // The shortcut table is cleared after each walk: a walk that never reaches g has no horizon for it.
  shortcuts.compute({ mv(home, a_out) });
  EXPECT_EQ(shortcuts.of(0, g), 0);
}
