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

struct PairResult
{
  int start = -1;
  int goal = -1;
  bool success = false;
  bool optimal = false;
  int steps = 0;           ///< steps taken in the rollout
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

/// Greedy rollout of every ordered (start, goal), start ∈ {Home} ∪ G, goal ∈ G, start ≠ goal, at most |S| steps.
/// Success: the goal is reached without entering U. Optimal: success in exactly the tree distance.
EvaluationResult evaluate(const NavMdp& mdp, const TreeDistances& distances, const Policy& policy);

/// The BFS oracle: always the first action of the shortest path.
Policy oraclePolicy(const TreeDistances& distances);
}  // namespace lifelong_nav
