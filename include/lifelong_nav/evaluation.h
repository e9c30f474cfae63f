/// @file evaluation.h
/// Shortest routes (BFS on trees, Dijkstra on graph maps) and the evaluator of docs/mdp.md over any greedy policy.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "lifelong_nav/mdp.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// All-pairs shortest routes between real nodes (U excluded): BFS on a tree map (one route between any two nodes),
/// Dijkstra over edge lengths on a graph map, where the learned route must be the metric shortest (docs/mdp.md).
/// Ties between routes of equal length go to the lower state index, so the oracle is deterministic.
class ShortestPaths
{
public:
  explicit ShortestPaths(const TopoMap& map);
  /// Edges of the shortest route between two real nodes.
  int distance(int from, int to) const
  {
    return steps_[static_cast<size_t>(from) * n_ + static_cast<size_t>(to)];
  }
  /// Length of the shortest route, metres (the polylines through the edges' via corners); a table look-up on a graph
  /// map, a walk along the one route on a tree map.
  double length(int from, int to) const;
  /// The first action of the shortest route from `from` to `to` (from ≠ to).
  Action firstAction(int from, int to) const;
  /// The node sequence of the shortest route, both ends included.
  std::vector<int> path(int from, int to) const;

private:
  const TopoMap* map_;
  size_t n_;
  std::vector<int> steps_;
  std::vector<double> length_;
  std::vector<int8_t> first_;  ///< n x n: first action from row to column, -1 on the diagonal
};

/// Length of a node path along its edges, metres; the path must follow edges of `map` (ArgumentError otherwise).
double routeLength(const TopoMap& map, const std::vector<int>& path);
/// Routes count as equally short within this many metres (docs/mdp.md): a learned route is optimal when its length is
/// within kOptimalToleranceM of Dijkstra's.
constexpr double kOptimalToleranceM = 1e-3;

/// A greedy policy: the action to take in `state` when heading for `goal_state`.
using Policy = std::function<Action(int state, int goal_state)>;
/// A policy that may have no action for a (state, goal): it returns false then (e.g. a source agent at a state the
/// source map lacks, docs/transfer.md).
using PartialPolicy = std::function<bool(int state, int goal_state, Action* action)>;

/// How a greedy rollout ended.
enum class RolloutEnd
{
  Goal,       ///< reached the goal
  Unknown,    ///< entered U
  Loop,       ///< re-entered a state: a deterministic policy would circle forever
  StepLimit,  ///< |S| steps without reaching the goal
  NoAction    ///< the policy had no action (PartialPolicy only)
};
const char* toString(RolloutEnd end);

/// One greedy rollout (docs/mdp.md): the states visited, the start first.
struct Rollout
{
  std::vector<int> path;
  int steps = 0;
  RolloutEnd end = RolloutEnd::StepLimit;
  bool success() const
  {
    return end == RolloutEnd::Goal;
  }
};

/// The one greedy rollout of the package: from `start`, follow `policy` towards `goal_state` for at most |S| steps;
/// stop at the goal, at U, on re-entering a state (a loop) or when the policy has no action. Every evaluation, the
/// transfer's β₀ from source success, plan_route and the planner node use it.
Rollout rollout(const NavMdp& mdp, int start, int goal_state, const PartialPolicy& policy);
Rollout rollout(const NavMdp& mdp, int start, int goal_state, const Policy& policy);

struct PairResult
{
  int start = -1;
  int goal = -1;
  bool success = false;
  bool optimal = false;
  int steps = 0;           ///< steps taken in the rollout
  RolloutEnd end = RolloutEnd::StepLimit;
  int shortest_steps = 0;  ///< edges of the shortest route
  double length = 0.0;     ///< m, of the route taken up to where it stopped (U excluded)
  double shortest_length = 0.0;  ///< m, of the shortest route
  std::vector<int> path;   ///< states visited, start first
};

struct EvaluationResult
{
  int pairs = 0;
  int successes = 0;
  int optimal = 0;
  std::vector<PairResult> results;
  double testSuccessRate() const
  {
    return pairs ? static_cast<double>(successes) / pairs : 0.0;
  }
  double optimalPathRate() const
  {
    return pairs ? static_cast<double>(optimal) / pairs : 0.0;
  }
};

/// A rollout from `start` to `goal` judged by the rules below: success, and optimal (the same steps as the shortest
/// route on a tree map, its length within kOptimalToleranceM of the shortest on a graph map). Every judge of a route
/// (evaluate, plan_route) uses it.
PairResult judgeRollout(const NavMdp& mdp, const ShortestPaths& distances, int start, int goal, Rollout r);

/// rollout() of every ordered (start, goal), start ∈ {Home} ∪ G, goal ∈ G, start ≠ goal (docs/mdp.md).
/// Success: the goal is reached without entering U. Optimal: success in exactly the tree distance on a tree map, within
/// kOptimalToleranceM of the shortest length on a graph map.
/// A failed pair's path ends where its rollout stopped.
EvaluationResult evaluate(const NavMdp& mdp, const ShortestPaths& distances, const PartialPolicy& policy);
EvaluationResult evaluate(const NavMdp& mdp, const ShortestPaths& distances, const Policy& policy);

/// The oracle (BFS on trees, Dijkstra on graph maps): always the first action of the shortest route.
Policy oraclePolicy(const ShortestPaths& distances);
}  // namespace lifelong_nav
