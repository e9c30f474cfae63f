/// @file evaluation.h
/// Tree distances (BFS) and the evaluator of docs/mdp.md over any greedy policy.
#pragma once

#include <functional>
#include <vector>

#include "lifelong_nav/mdp.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// All-pairs shortest paths in the tree by BFS from every node (U excluded).
class TreeDistances
{
public:
  explicit TreeDistances(const TopoMap& map);

  /// Edges between two real nodes.
  int distance(int from, int to) const
  {
    return dist_[static_cast<size_t>(from) * n_ + static_cast<size_t>(to)];
  }
  /// The first action of the shortest path from `from` to `to` (from ≠ to).
  Action firstAction(int from, int to) const;
  /// The node sequence of the shortest path, both ends included.
  std::vector<int> path(int from, int to) const;

private:
  const TopoMap* map_;
  size_t n_;
  std::vector<int> dist_;
};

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
  int tree_distance = 0;   ///< BFS distance, the optimum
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

/// rollout() of every ordered (start, goal), start ∈ {Home} ∪ G, goal ∈ G, start ≠ goal (docs/mdp.md).
/// Success: the goal is reached without entering U. Optimal: success in exactly the tree distance.
/// A failed pair's path ends where its rollout stopped.
EvaluationResult evaluate(const NavMdp& mdp, const TreeDistances& distances, const PartialPolicy& policy);
EvaluationResult evaluate(const NavMdp& mdp, const TreeDistances& distances, const Policy& policy);

/// The BFS oracle: always the first action of the shortest path.
Policy oraclePolicy(const TreeDistances& distances);
}  // namespace lifelong_nav
