// TreeDistances and the evaluator: the BFS oracle is perfect on every map; `backward` always fails.
#include <gtest/gtest.h>

#include "lifelong_nav/evaluation.h"

using namespace lifelong_nav;

namespace
{
const std::string kRoot = LN_SOURCE_DIR;
}

TEST(TreeDistances, SmallMapByHand)
{
  const TopoMap map = TopoMap::load(kRoot + "/test/fixtures/maps/small.yaml");
  const TreeDistances d(map);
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
  const TreeDistances d(map);
  const EvaluationResult r = evaluate(mdp, d, oraclePolicy(d));
  EXPECT_EQ(r.pairs, 9);
  EXPECT_EQ(r.successes, 9);
  EXPECT_EQ(r.optimal, 9);
  ASSERT_EQ(r.results.size(), 9u);
  EXPECT_EQ(r.results[0].start, map.home());
  EXPECT_EQ(r.results[0].goal, map.find("D1"));
  EXPECT_EQ(r.results[0].path, (std::vector<int>{ map.home(), map.find("V1"), map.find("D1") }));
}

TEST(Evaluator, DetourIsSuccessButNotOptimal)
{
  const TopoMap map = TopoMap::load(kRoot + "/test/fixtures/maps/small.yaml");
  const NavMdp mdp(map);
  const TreeDistances d(map);
  const int v1 = map.find("V1"), d1 = map.find("D1");
  // Detour through D2 on the way from Home to D1, otherwise the oracle.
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
  EXPECT_EQ(r.successes, 9);
  EXPECT_EQ(r.optimal, 8);
  EXPECT_NEAR(r.optimalPathRate(), 8.0 / 9.0, 1e-12);
}

class OnShippedMap : public ::testing::TestWithParam<const char*>
{
};

TEST_P(OnShippedMap, OracleIsPerfectAndBackwardScoresZero)
{
  const TopoMap map = TopoMap::load(kRoot + "/maps/" + GetParam());
  const NavMdp mdp(map);
  const TreeDistances d(map);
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
