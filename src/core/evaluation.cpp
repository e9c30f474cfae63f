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

const char* toString(RolloutEnd end)
{
  switch (end)
  {
    case RolloutEnd::Goal:
      return "goal";
    case RolloutEnd::Unknown:
      return "unknown";
    case RolloutEnd::Loop:
      return "loop";
    case RolloutEnd::StepLimit:
      return "step_limit";
    case RolloutEnd::NoAction:
      return "no_action";
  }
  return "?";
}

Rollout rollout(const NavMdp& mdp, int start, int goal_state, const PartialPolicy& policy)
{
  Rollout r;
  const int unknown = mdp.map().unknownState();
  // Visited marks: a greedy policy is deterministic in (state, goal), so re-entering a state means a loop that can
  // never reach the goal. Stopping there changes no success or optimal count and saves the walk to |S| steps.
  std::vector<char> seen(static_cast<size_t>(mdp.numStates()), 0);
  int s = start;
  r.path.push_back(s);
  seen[static_cast<size_t>(s)] = 1;
  while (true)
  {
    if (r.steps >= mdp.maxSteps())
    {
      r.end = RolloutEnd::StepLimit;
      break;
    }
    Action a;
    if (!policy(s, goal_state, &a))
    {
      r.end = RolloutEnd::NoAction;
      break;
    }
    s = mdp.transition(s, a);
    ++r.steps;
    r.path.push_back(s);
    if (s == goal_state)
    {
      r.end = RolloutEnd::Goal;
      break;
    }
    if (s == unknown)
    {
      r.end = RolloutEnd::Unknown;
      break;
    }
    if (seen[static_cast<size_t>(s)])
    {
      r.end = RolloutEnd::Loop;
      break;
    }
    seen[static_cast<size_t>(s)] = 1;
  }
  return r;
}

namespace
{
PartialPolicy total(const Policy& policy)
{
  return [&policy](int s, int g, Action* a) {
    *a = policy(s, g);
    return true;
  };
}
}  // namespace

Rollout rollout(const NavMdp& mdp, int start, int goal_state, const Policy& policy)
{
  return rollout(mdp, start, goal_state, total(policy));
}

EvaluationResult evaluate(const NavMdp& mdp, const TreeDistances& distances, const PartialPolicy& policy)
{
  EvaluationResult result;
  for (int start : mdp.startStates())
    for (int goal : mdp.map().goals())
    {
      if (start == goal)
        continue;
      Rollout r = rollout(mdp, start, goal, policy);
      PairResult pr;
      pr.start = start;
      pr.goal = goal;
      pr.tree_distance = distances.distance(start, goal);
      pr.success = r.success();
      pr.steps = r.steps;
      pr.end = r.end;
      pr.optimal = pr.success && pr.steps == pr.tree_distance;
      pr.path = std::move(r.path);
      ++result.pairs;
      result.successes += pr.success;
      result.optimal += pr.optimal;
      result.results.push_back(std::move(pr));
    }
  return result;
}

EvaluationResult evaluate(const NavMdp& mdp, const TreeDistances& distances, const Policy& policy)
{
  return evaluate(mdp, distances, total(policy));
}

Policy oraclePolicy(const TreeDistances& distances)
{
  return [&distances](int state, int goal) { return distances.firstAction(state, goal); };
}
}  // namespace lifelong_nav
