// Graph maps (docs/map_format.md "Graph maps", docs/mdp.md "Graph maps"): edge slots ordered by heading, the graph
// MDP with steps that last their edge's length, the Dijkstra oracle and metric optimality, and a fast-profile DQN
// that learns the metric-shortest routes where the fewest-hops ones are longer.
#include <gtest/gtest.h>

#include <cmath>

#include "lifelong_nav/dqn.h"
#include "lifelong_nav/evaluation.h"
#include "lifelong_nav/model_file.h"
#include "lifelong_nav/profiles.h"
#include "lifelong_nav/route.h"
#include "lifelong_nav/topo_map.h"
#include "lifelong_nav/transfer.h"

using namespace lifelong_nav;

namespace
{
const std::string kRoot = LN_SOURCE_DIR;

TopoMap ring()
{
  return TopoMap::load(kRoot + "/test/fixtures/maps/graph_ring.yaml");
}
}  // namespace

TEST(GraphMap, EdgesCyclesAndSlotsByHeading)
{
  const TopoMap map = ring();
  const auto s = [&](const char* n) { return map.find(n); };
  EXPECT_TRUE(map.isGraph());
  EXPECT_EQ(map.numNodes(), 8);
  EXPECT_EQ(map.edges().size(), 8u);  // W1 and D2 by parent, six links
  EXPECT_EQ(map.numCycles(), 1);
  EXPECT_EQ(map.numActions(), 3);  // Home, W1 and P-nodes: Home has P1, W1, D3
  EXPECT_EQ(map.parent(s("W1")), -1) << "a graph map keeps no tree";
  // Home's edges by heading counter-clockwise from +x: P1 (0), W1 (atan2(6, 5)), D3 via (-1, 0.5) (about 153°).
  const std::vector<int>& home = map.slots(s("Home"));
  ASSERT_EQ(home.size(), 3u);
  EXPECT_EQ(map.edges()[static_cast<size_t>(home[0])].other(s("Home")), s("P1"));
  EXPECT_EQ(map.edges()[static_cast<size_t>(home[1])].other(s("Home")), s("W1"));
  EXPECT_EQ(map.edges()[static_cast<size_t>(home[2])].other(s("Home")), s("D3"));
  // D3's only edge leaves towards its corner (-1, 0.5), i.e. north-east; its length goes through the corner.
  const TopoEdge& d3 = map.edges()[static_cast<size_t>(map.edgeBetween(s("D3"), s("Home")))];
  EXPECT_NEAR(d3.length, 2.0 * std::hypot(1.0, 0.5), 1e-12);
  EXPECT_EQ(map.edgeBetween(s("D1"), s("Home")), -1);
  EXPECT_EQ(map.depth(), 3);  // D2 is Home -> W1 -> D2, D1 two edges away by W1
}

TEST(GraphMap, TreeMapsKeepTheirFourActionsAndFingerprint)
{
  const TopoMap small = TopoMap::load(kRoot + "/test/fixtures/maps/small.yaml");
  EXPECT_FALSE(small.isGraph());
  EXPECT_EQ(small.numActions(), 4);
  EXPECT_EQ(small.numCycles(), 0);
  // The slots of a tree map are left, right, forward, parent: V1 has D1 left, D2 right, V2 forward, Home back.
  const int v1 = small.find("V1");
  const std::vector<int>& slots = small.slots(v1);
  ASSERT_EQ(slots.size(), 4u);
  EXPECT_EQ(small.edges()[static_cast<size_t>(slots[0])].other(v1), small.find("D1"));
  EXPECT_EQ(small.edges()[static_cast<size_t>(slots[3])].other(v1), small.find("Home"));
  const NavMdp mdp(small);
  EXPECT_FALSE(mdp.metric());
  EXPECT_EQ(mdp.transition(v1, Action::Backward), small.find("Home"));
  EXPECT_EQ(mdp.discount(v1, Action::Left), kPaperGamma);
  EXPECT_EQ(mdp.stepWeight(v1, Action::Left), 1.0);
}

TEST(GraphMap, FingerprintFollowsTheSlotsNotSmallMoves)
{
  const std::string base = "name: g\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n"
                           "  - {name: A, kind: destination, x: 2, y: 0}\n"
                           "  - {name: B, kind: destination, x: 0, y: 2}\n";
  const std::string links = "links:\n  - {from: Home, to: A}\n  - {from: Home, to: B}\n  - {from: A, to: B}\n";
  const TopoMap g = TopoMap::fromYaml(base + links, "g");
  const std::string moved = "name: g\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n"
                            "  - {name: A, kind: destination, x: 2.5, y: 0.1}\n"
                            "  - {name: B, kind: destination, x: 0, y: 2}\n";
  EXPECT_EQ(TopoMap::fromYaml(moved + links, "g").fingerprint(), g.fingerprint());
  // A moved round to the other side of B reorders Home's slots: a model of g would mean other moves.
  const std::string swapped = "name: g\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n"
                              "  - {name: A, kind: destination, x: -2, y: 3}\n"
                              "  - {name: B, kind: destination, x: 0, y: 2}\n";
  EXPECT_NE(TopoMap::fromYaml(swapped + links, "g").fingerprint(), g.fingerprint());
}

TEST(GraphMdp, SlotsLeadToNeighboursAndMissingSlotsToU)
{
  const TopoMap map = ring();
  const NavMdp mdp(map);
  const auto s = [&](const char* n) { return map.find(n); };
  EXPECT_TRUE(mdp.metric());
  EXPECT_EQ(mdp.numActions(), 3);
  EXPECT_EQ(mdp.transition(s("Home"), static_cast<Action>(0)), s("P1"));
  EXPECT_EQ(mdp.transition(s("Home"), static_cast<Action>(2)), s("D3"));
  // D2 has one edge: slots 1 and 2 lead to U, as an action without an edge does on a tree.
  EXPECT_EQ(mdp.transition(s("D2"), static_cast<Action>(0)), s("W1"));
  EXPECT_EQ(mdp.transition(s("D2"), static_cast<Action>(1)), map.unknownState());
  EXPECT_EQ(mdp.transition(s("D2"), static_cast<Action>(2)), map.unknownState());
  EXPECT_EQ(mdp.transition(map.unknownState(), static_cast<Action>(0)), map.unknownState());
}

TEST(GraphMdp, StepsLastTheirLengthAndARoutesReturnFallsWithItsLength)
{
  const TopoMap map = ring();
  const double gamma = 0.95;
  const NavMdp mdp(map, Rewards(), gamma);
  const auto s = [&](const char* n) { return map.find(n); };
  double mean = 0.0;
  for (const TopoEdge& e : map.edges())
    mean += e.length;
  mean /= static_cast<double>(map.edges().size());
  const Action east = static_cast<Action>(0);
  EXPECT_NEAR(mdp.duration(s("Home"), east), 2.5 / mean, 1e-12);
  EXPECT_NEAR(mdp.discount(s("Home"), east), std::pow(gamma, 2.5 / mean), 1e-12);
  EXPECT_NEAR(mdp.stepWeight(s("Home"), east), (1.0 - std::pow(gamma, 2.5 / mean)) / (1.0 - gamma), 1e-12);
  // The discounted return of a route, summed from the MDP's own rewards and discounts, is
  // R_step (1 - γ^L) / (1 - γ) + R_goal γ^L for the route's whole duration L: it depends on the length alone, so
  // the four-edge 10 m route beats the two-edge 15.6 m one that BFS would choose.
  auto routeReturn = [&](const std::vector<int>& path) {
    Episode ep(mdp, path.front(), path.back());
    double ret = 0.0, disc = 1.0, duration = 0.0;
    for (size_t i = 1; i < path.size(); ++i)
    {
      int a = 0;
      while (mdp.transition(ep.state(), static_cast<Action>(a)) != path[i])
        ++a;
      const Action act = static_cast<Action>(a);
      duration += mdp.duration(ep.state(), act);
      const double d = mdp.discount(ep.state(), act);
      ret += disc * ep.step(act).reward;
      disc *= d;
    }
    EXPECT_TRUE(ep.reachedGoal());
    EXPECT_NEAR(ret, -(1.0 - std::pow(gamma, duration)) / (1.0 - gamma) + 100.0 * std::pow(gamma, duration), 1e-9);
    return ret;
  };
  const double flat = routeReturn({s("Home"), s("P1"), s("P2"), s("P3"), s("D1")});
  const double over = routeReturn({s("Home"), s("W1"), s("D1")});
  EXPECT_GT(flat, over);
}

TEST(ShortestPathsGraph, DijkstraByLengthNotByHops)
{
  const TopoMap map = ring();
  const ShortestPaths d(map);
  const auto s = [&](const char* n) { return map.find(n); };
  EXPECT_NEAR(d.length(s("Home"), s("D1")), 10.0, 1e-12);
  EXPECT_EQ(d.distance(s("Home"), s("D1")), 4);
  EXPECT_EQ(d.path(s("Home"), s("D1")), (std::vector<int>{ s("Home"), s("P1"), s("P2"), s("P3"), s("D1") }));
  // From W1 the direct edge to D1 (7.81 m) beats going back round Home (7.81 + 10).
  EXPECT_EQ(d.path(s("W1"), s("D1")), (std::vector<int>{ s("W1"), s("D1") }));
  EXPECT_NEAR(d.length(s("D2"), s("D3")), 2.0 + std::hypot(5.0, 6.0) + 2.0 * std::hypot(1.0, 0.5), 1e-9);
  EXPECT_NEAR(routeLength(map, d.path(s("D3"), s("D1"))), d.length(s("D3"), s("D1")), 1e-12);
  // The oracle is optimal on every pair, by length.
  const NavMdp mdp(map);
  const EvaluationResult ev = evaluate(mdp, d, oraclePolicy(d));
  EXPECT_EQ(ev.optimal, ev.pairs);
  EXPECT_EQ(ev.successes, ev.pairs);
  // Home is reached the short way too (route.h), not along any parent chain.
  EXPECT_EQ(pathToHome(map, s("D1")), (std::vector<int>{ s("D1"), s("P3"), s("P2"), s("P1"), s("Home") }));
}

TEST(ShortestPathsGraph, ARouteThatArrivesTheLongWayIsNotOptimal)
{
  const TopoMap map = ring();
  const NavMdp mdp(map);
  const ShortestPaths d(map);
  const auto s = [&](const char* n) { return map.find(n); };
  // A policy that always takes the fewest-hops way: Home -> W1 -> D1 arrives, in fewer steps, but 5.6 m longer.
  const Policy hops = [&](int state, int goal) -> Action {
    if (state == s("Home") && goal == s("D1"))
      return static_cast<Action>(1);  // W1
    if (state == s("W1") && goal == s("D1"))
    {
      const std::vector<int>& sl = map.slots(state);
      for (size_t k = 0; k < sl.size(); ++k)
        if (map.edges()[static_cast<size_t>(sl[k])].other(state) == s("D1"))
          return static_cast<Action>(k);
    }
    return d.firstAction(state, goal);
  };
  const PairResult pr = judgeRollout(mdp, d, s("Home"), s("D1"), rollout(mdp, s("Home"), s("D1"), hops));
  EXPECT_TRUE(pr.success);
  EXPECT_FALSE(pr.optimal);
  EXPECT_EQ(pr.steps, 2);
  EXPECT_NEAR(pr.length, 2.0 * std::hypot(5.0, 6.0), 1e-9);
  EXPECT_NEAR(pr.shortest_length, 10.0, 1e-12);
}

TEST(GraphRoutes, PosesFollowTheLinksCornersInTravelOrder)
{
  const TopoMap map = ring();
  const auto s = [&](const char* n) { return map.find(n); };
  const std::vector<Point2> there = routePoses(map, { s("Home"), s("D3") });
  ASSERT_EQ(there.size(), 3u);
  EXPECT_DOUBLE_EQ(there[1].x, -1.0);  // the link is written D3 -> Home; travelled Home -> D3 it is the same corner
  EXPECT_DOUBLE_EQ(there[2].x, -2.0);
  EXPECT_THROW(routePoses(map, { s("Home"), s("D1") }), ArgumentError);
}

TEST(GraphDqn, FastProfileLearnsTheMetricShortestRoutes)
{
  const TopoMap map = ring();
  DqnConfig c = resolveConfig("fast", map);
  const NavMdp mdp(map, Rewards(), c.gamma);
  DqnAgent agent(mdp, c, 0);
  Trainer trainer(mdp, agent, 0);
  const TrainingRun run = trainer.run();
  const EvaluationResult ev = evaluate(mdp, ShortestPaths(map), agent.policy());
  EXPECT_EQ(ev.optimal, ev.pairs) << "after " << run.episodes << " episodes";
  EXPECT_EQ(agent.network().shape().outputs, 3);
}

TEST(GraphDqn, RefusesAnMdpBuiltForAnotherGamma)
{
  const TopoMap map = ring();
  DqnConfig c = resolveConfig("fast", map);
  c.gamma = 0.9;
  const NavMdp mdp(map);  // weighs its steps for 0.95
  EXPECT_THROW(DqnAgent(mdp, c, 0), ArgumentError);
}

TEST(GraphTransfer, ActionsMapByThePlaceTheyLeadTo)
{
  // A tree map and a graph map of the same places: the tree's `forward` from Home leads to V1; in the graph map
  // V1 is Home's slot of the edge to it, whatever its number.
  const TopoMap tree = TopoMap::fromYaml("name: t\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n"
                                         "  - {name: V1, kind: waypoint, x: 2, y: 0, parent: Home, branch: forward}\n"
                                         "  - {name: D1, kind: destination, x: 2, y: 2, parent: V1, branch: left}\n",
                                         "t");
  const TopoMap graph = TopoMap::fromYaml("name: g\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n"
                                          "  - {name: D1, kind: destination, x: 2, y: 2}\n"
                                          "  - {name: V1, kind: waypoint, x: 2, y: 0}\n"
                                          "  - {name: D2, kind: destination, x: 4, y: 0}\n"
                                          "links:\n  - {from: Home, to: V1}\n  - {from: V1, to: D1}\n"
                                          "  - {from: Home, to: D1}\n  - {from: V1, to: D2}\n",
                                          "g");
  const ActionMapping map(tree, graph);
  Action out;
  ASSERT_TRUE(map(tree.find("Home"), Action::Forward, graph.find("Home"), &out));
  EXPECT_EQ(NavMdp(graph).transition(graph.find("Home"), out), graph.find("V1"));
  // `left` at Home leads to U in the tree; Home has two of the graph's three slots, so slot 2 is its move into U.
  ASSERT_TRUE(map(tree.find("Home"), Action::Left, graph.find("Home"), &out));
  EXPECT_EQ(NavMdp(graph).transition(graph.find("Home"), out), graph.unknownState());
  // Graph -> tree: Home's edge to D1 does not exist in the tree.
  const ActionMapping back(graph, tree);
  const std::vector<int>& slots = graph.slots(graph.find("Home"));
  for (size_t k = 0; k < slots.size(); ++k)
    if (graph.edges()[static_cast<size_t>(slots[k])].other(graph.find("Home")) == graph.find("D1"))
    {
      EXPECT_FALSE(back(graph.find("Home"), static_cast<Action>(k), tree.find("Home"), &out));
    }
}

TEST(GraphModel, AModelOfAGraphMapWithMoreThanFourActionsLoadsForItsMap)
{
  // A hub of five corridors: the network has five outputs, and its model file must load for the map (and only it).
  const std::string text = "name: hub\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n"
                           "  - {name: D1, kind: destination, x: 2, y: 0}\n  - {name: D2, kind: destination, x: 0, y: 2}\n"
                           "  - {name: D3, kind: destination, x: -2, y: 0}\n  - {name: D4, kind: destination, x: 0, y: -2}\n"
                           "  - {name: D5, kind: destination, x: 1.5, y: 1.5}\n"
                           "links:\n  - {from: Home, to: D1}\n  - {from: Home, to: D2}\n  - {from: Home, to: D3}\n"
                           "  - {from: Home, to: D4}\n  - {from: Home, to: D5}\n";
  const TopoMap map = TopoMap::fromYaml(text, "hub.yaml");
  ASSERT_EQ(map.numActions(), 5);
  const DqnConfig c = resolveConfig("fast", map);
  const NavMdp mdp(map, Rewards(), c.gamma);
  DqnAgent agent(mdp, c, 0);
  const std::string path = ::testing::TempDir() + "hub.model";
  saveModel(path, makeModelInfo(map, agent.network()), agent.network());
  const Model m = loadModel(path);
  EXPECT_EQ(m.network.shape().outputs, 5);
  EXPECT_NO_THROW(checkModelMatchesMap(m.info, map, path));
  EXPECT_NO_THROW(greedyPolicy(map, m.network));
  const TopoMap ring_map = ring();
  EXPECT_THROW(checkModelMatchesMap(m.info, ring_map, path), ModelError);
}
