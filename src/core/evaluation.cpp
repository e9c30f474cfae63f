#include "lifelong_nav/evaluation.h"

#include <deque>

namespace lifelong_nav
{
TreeDistances::TreeDistances(const TopoMap& map) : map_(&map), n_(static_cast<size_t>(map.numNodes()))
{
  dist_.assign(n_ * n_, -1);
  std::deque<int> queue;
  for (size_t src = 0; src < n_; ++src)
  {
    int* row = &dist_[src * n_];
    row[src] = 0;
    queue.assign(1, static_cast<int>(src));
    while (!queue.empty())
    {
      const int s = queue.front();
      queue.pop_front();
      const TopoNode& node = map.node(s);
      auto visit = [&](int t) {
        if (t >= 0 && row[t] < 0)
        {
          row[t] = row[s] + 1;
          queue.push_back(t);
        }
      };
      for (int c : node.children)
        visit(c);
      visit(node.parent);
    }
  }
}

Action TreeDistances::firstAction(int from, int to) const
{
  if (from == to)
    throw ArgumentError("firstAction: start and goal are the same node '" + map_->stateName(from) + "'");
  const TopoNode& node = map_->node(from);
  for (int b = 0; b < 3; ++b)
  {
    const int c = node.children[static_cast<size_t>(b)];
    if (c >= 0 && distance(c, to) == distance(from, to) - 1)
      return static_cast<Action>(b);
  }
  return Action::Backward;
}

std::vector<int> TreeDistances::path(int from, int to) const
{
  std::vector<int> p{ from };
  while (p.back() != to)
  {
    const int s = p.back();
    const Action a = firstAction(s, to);
    p.push_back(a == Action::Backward ? map_->parent(s) : map_->child(s, static_cast<Branch>(a)));
  }
  return p;
}

EvaluationResult evaluate(const NavMdp& mdp, const TreeDistances& distances, const Policy& policy)
{
  EvaluationResult result;
  for (int start : mdp.startStates())
    for (int goal : mdp.map().goals())
    {
      if (start == goal)
        continue;
      PairResult pr;
      pr.start = start;
      pr.goal = goal;
      pr.tree_distance = distances.distance(start, goal);
      Episode episode(mdp, start, goal);
      while (!episode.done())
        episode.step(policy(episode.state(), goal));
      pr.success = episode.reachedGoal();
      pr.steps = episode.steps();
      pr.optimal = pr.success && pr.steps == pr.tree_distance;
      pr.path = episode.path();
      ++result.pairs;
      result.successes += pr.success;
      result.optimal += pr.optimal;
      result.results.push_back(std::move(pr));
    }
  return result;
}

Policy oraclePolicy(const TreeDistances& distances)
{
  return [&distances](int state, int goal) { return distances.firstAction(state, goal); };
}
}  // namespace lifelong_nav
