// ShortestPaths and the evaluator: the BFS oracle is perfect on every map; `backward` always fails.
#include <gtest/gtest.h>

#include "lifelong_nav/evaluation.h"

using namespace lifelong_nav;

namespace
{
const std::string kRoot = LN_SOURCE_DIR;
}

TEST(ShortestPaths, SmallMapByHand)
{
  const TopoMap map = TopoMap::load(kRoot + "/test/fixtures/maps/small.yaml");
  const ShortestPaths d(map);
  const auto s = [&](const char* n) { return map.find(n); };
  EXPECT_EQ(d.distance(s("Home"), s("Home")), 0);
  EXPECT_EQ(d.distance(s("Home"), s("D3")), 3);
  EXPECT_EQ(d.distance(s("D1"), s("D2")), 2);
  EXPECT_EQ(d.distance(s("D1"), s("V3")), 3);
  EXPECT_EQ(d.distance(s("V3"), s("D1")), 3);
  EXPECT_EQ(d.firstAction(s("D1"), s("D3")), Action::Backward);
  EXPECT_EQ(d.firstAction(s("V1"), s("D3")), Action::Forward);
  EXPECT_EQ(d.firstAction(s("V2"), s("D3")), Action::Left);
  EXPECT_EQ(d.path(s("D2"), s("D3")), (std::vector<int>{ s("D2"), s("V1"), s("V2"), s("D3") }));
}

TEST(Evaluator, SmallMapPairsAndPaths)
{
  const TopoMap map = TopoMap::load(kRoot + "/test/fixtures/maps/small.yaml");
  const NavMdp mdp(map);
  const ShortestPaths d(map);
  const EvaluationResult r = evaluate(mdp, d, oraclePolicy(d));
  EXPECT_EQ(r.pairs, 9);
  EXPECT_EQ(r.successes, 9);
  EXPECT_EQ(r.optimal, 9);
  ASSERT_EQ(r.results.size(), 9u);
  EXPECT_EQ(r.results[0].start, map.home());
  EXPECT_EQ(r.results[0].goal, map.find("D1"));
  EXPECT_EQ(r.results[0].path, (std::vector<int>{ map.home(), map.find("V1"), map.find("D1") }));
}

TEST(Evaluator, ADetourReentersAStateAndIsStoppedAsALoop)
{
  // In a tree every walk to the goal other than the shortest one re-enters a node, and a greedy policy is a function
  // of (state, goal): re-entering means circling forever. So the rollout stops there, and for such policies success
  // implies an optimal path (docs/mdp.md). A policy with memory that detours once shows the stop.
  const TopoMap map = TopoMap::load(kRoot + "/test/fixtures/maps/small.yaml");
  const NavMdp mdp(map);
  const ShortestPaths d(map);
  const int v1 = map.find("V1"), d1 = map.find("D1"), d2 = map.find("D2");
  bool went = false;
  const Policy detour = [&](int s, int goal) {
    if (goal == d1 && s == v1 && !went)
    {
      went = true;
      return Action::Right;
    }
    return d.firstAction(s, goal);
  };
  const EvaluationResult r = evaluate(mdp, d, detour);
  EXPECT_EQ(r.successes, 8);
  EXPECT_EQ(r.optimal, 8);
  const PairResult& home_d1 = r.results[0];
  ASSERT_EQ(home_d1.goal, d1);
  EXPECT_FALSE(home_d1.success);
  EXPECT_EQ(home_d1.end, RolloutEnd::Loop);
  EXPECT_EQ(home_d1.path, (std::vector<int>{ map.home(), v1, d2, v1 }));
}

TEST(Rollout, EndsAtGoalUnknownLoopOrNoAction)
{
  const TopoMap map = TopoMap::load(kRoot + "/test/fixtures/maps/small.yaml");
  const NavMdp mdp(map);
  const ShortestPaths d(map);
  const int d1 = map.find("D1");
  const Rollout ok = rollout(mdp, map.home(), d1, oraclePolicy(d));
  EXPECT_EQ(ok.end, RolloutEnd::Goal);
  EXPECT_EQ(ok.steps, d.distance(map.home(), d1));
  const Rollout u = rollout(mdp, map.home(), d1, [](int, int) { return Action::Backward; });
  EXPECT_EQ(u.end, RolloutEnd::Unknown);
  EXPECT_EQ(u.path.back(), map.unknownState());
  const Rollout none = rollout(mdp, map.home(), d1, PartialPolicy([](int, int, Action*) { return false; }));
  EXPECT_EQ(none.end, RolloutEnd::NoAction);
  EXPECT_EQ(none.steps, 0);
  // Back and forth re-enters Home: a loop. (In a tree a walk without re-entering a node is shorter than |S|, so the
  // |S| step limit is a bound that a rollout never reaches first.)
  int calls = 0;
  const Rollout limit = rollout(mdp, map.home(), d1, PartialPolicy([&](int s, int, Action* a) {
    ++calls;
    *a = s == map.home() ? Action::Forward : Action::Backward;
    return true;
  }));
  EXPECT_EQ(limit.end, RolloutEnd::Loop);  // Home → V1 → Home re-enters Home
  EXPECT_LE(limit.steps, mdp.maxSteps());
  EXPECT_EQ(calls, limit.steps);
}

class OnShippedMap : public ::testing::TestWithParam<const char*>
{
};

TEST_P(OnShippedMap, OracleIsPerfectAndBackwardScoresZero)
{
  const TopoMap map = TopoMap::load(kRoot + "/maps/" + GetParam());
  const NavMdp mdp(map);
  const ShortestPaths d(map);
  const int expected_pairs = (map.numGoals() + 1) * map.numGoals() - map.numGoals();
  const EvaluationResult oracle = evaluate(mdp, d, oraclePolicy(d));
  EXPECT_EQ(oracle.pairs, expected_pairs);
  EXPECT_DOUBLE_EQ(oracle.testSuccessRate(), 1.0);
  EXPECT_DOUBLE_EQ(oracle.optimalPathRate(), 1.0);
  for (const PairResult& pr : oracle.results)
    EXPECT_EQ(static_cast<int>(pr.path.size()) - 1, d.distance(pr.start, pr.goal));

  const EvaluationResult backward = evaluate(mdp, d, [](int, int) { return Action::Backward; });
  EXPECT_EQ(backward.pairs, expected_pairs);
  EXPECT_EQ(backward.successes, 0);
  EXPECT_DOUBLE_EQ(backward.testSuccessRate(), 0.0);
  EXPECT_DOUBLE_EQ(backward.optimalPathRate(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Maps, OnShippedMap,
                         ::testing::Values("house.yaml", "house_obstacle.yaml", "hospital.yaml", "maze.yaml"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string s = info.param;
                           return s.substr(0, s.find('.'));
                         });
