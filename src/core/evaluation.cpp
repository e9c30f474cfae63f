#include "lifelong_nav/evaluation.h"

#include <algorithm>
#include <deque>
#include <limits>
#include <queue>

namespace lifelong_nav
{
ShortestPaths::ShortestPaths(const TopoMap& map) : map_(&map), n_(static_cast<size_t>(map.numNodes()))
{
  steps_.assign(n_ * n_, -1);
  if (!map.isGraph())
  {
    // A tree has one route between two nodes: BFS from every node gives it.
    std::deque<int> queue;
    for (size_t src = 0; src < n_; ++src)
    {
      int* row = &steps_[src * n_];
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
    return;
  }
  // Dijkstra towards every target t: the tree of shortest routes into t gives every node's first action and its
  // route's edges. The heap orders by (length, state), and only a strictly shorter route replaces one found.
  length_.assign(n_ * n_, 0.0);
  first_.assign(n_ * n_, -1);
  std::vector<double> dist(n_);
  std::vector<int> hops(n_), via_slot(n_);
  std::vector<char> done(n_);
  using Item = std::pair<double, int>;
  for (size_t t = 0; t < n_; ++t)
  {
    std::fill(dist.begin(), dist.end(), std::numeric_limits<double>::infinity());
    std::fill(done.begin(), done.end(), 0);
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    dist[t] = 0.0;
    hops[t] = 0;
    via_slot[t] = -1;
    heap.push({0.0, static_cast<int>(t)});
    while (!heap.empty())
    {
      const int v = heap.top().second;
      heap.pop();
      if (done[static_cast<size_t>(v)])
        continue;
      done[static_cast<size_t>(v)] = 1;
      for (int id : map.slots(v))
      {
        const TopoEdge& e = map.edges()[static_cast<size_t>(id)];
        const int w = e.other(v);
        const double d = dist[static_cast<size_t>(v)] + e.length;
        if (done[static_cast<size_t>(w)] || !(d < dist[static_cast<size_t>(w)]))
          continue;
        dist[static_cast<size_t>(w)] = d;
        hops[static_cast<size_t>(w)] = hops[static_cast<size_t>(v)] + 1;
        // w's first action towards t is its slot of this edge.
        const std::vector<int>& ws = map.slots(w);
        via_slot[static_cast<size_t>(w)] = static_cast<int>(std::find(ws.begin(), ws.end(), id) - ws.begin());
        heap.push({d, w});
      }
    }
    for (size_t v = 0; v < n_; ++v)
    {
      steps_[v * n_ + t] = hops[v];
      length_[v * n_ + t] = dist[v];
      first_[v * n_ + t] = static_cast<int8_t>(via_slot[v]);
    }
  }
}

double ShortestPaths::length(int from, int to) const
{
  if (map_->isGraph())
    return length_[static_cast<size_t>(from) * n_ + static_cast<size_t>(to)];
  return routeLength(*map_, path(from, to));
}

Action ShortestPaths::firstAction(int from, int to) const
{
  if (from == to)
    throw ArgumentError("firstAction: start and goal are the same node '" + map_->stateName(from) + "'");
  if (map_->isGraph())
    return static_cast<Action>(first_[static_cast<size_t>(from) * n_ + static_cast<size_t>(to)]);
  const TopoNode& node = map_->node(from);
  for (int b = 0; b < 3; ++b)
  {
    const int c = node.children[static_cast<size_t>(b)];
    if (c >= 0 && distance(c, to) == distance(from, to) - 1)
      return static_cast<Action>(b);
  }
  return Action::Backward;
}

std::vector<int> ShortestPaths::path(int from, int to) const
{
  std::vector<int> p{ from };
  while (p.back() != to)
  {
    const int s = p.back();
    const int id = map_->slots(s)[static_cast<size_t>(firstAction(s, to))];
    p.push_back(map_->edges()[static_cast<size_t>(id)].other(s));
  }
  return p;
}

double routeLength(const TopoMap& map, const std::vector<int>& path)
{
  double len = 0.0;
  for (size_t i = 1; i < path.size(); ++i)
  {
    const int id = map.edgeBetween(path[i - 1], path[i]);
    if (id < 0)
      throw ArgumentError("route: no edge between " + map.stateName(path[i - 1]) + " and " + map.stateName(path[i]) +
                          " in map " + map.source());
    len += map.edges()[static_cast<size_t>(id)].length;
  }
  return len;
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

PairResult judgeRollout(const NavMdp& mdp, const ShortestPaths& distances, int start, int goal, Rollout r)
{
  PairResult pr;
  pr.start = start;
  pr.goal = goal;
  pr.shortest_steps = distances.distance(start, goal);
  pr.success = r.success();
  pr.steps = r.steps;
  pr.end = r.end;
  if (mdp.metric())
  {
    const size_t real = r.end == RolloutEnd::Unknown ? r.path.size() - 1 : r.path.size();
    pr.length = routeLength(mdp.map(), std::vector<int>(r.path.begin(), r.path.begin() + static_cast<long>(real)));
    pr.shortest_length = distances.length(start, goal);
    pr.optimal = pr.success && pr.length <= pr.shortest_length + kOptimalToleranceM;
  }
  else
    pr.optimal = pr.success && pr.steps == pr.shortest_steps;
  pr.path = std::move(r.path);
  return pr;
}

EvaluationResult evaluate(const NavMdp& mdp, const ShortestPaths& distances, const PartialPolicy& policy)
{
  EvaluationResult result;
  for (int start : mdp.startStates())
    for (int goal : mdp.map().goals())
    {
      if (start == goal)
        continue;
      PairResult pr = judgeRollout(mdp, distances, start, goal, rollout(mdp, start, goal, policy));
      ++result.pairs;
      result.successes += pr.success;
      result.optimal += pr.optimal;
      result.results.push_back(std::move(pr));
    }
  return result;
}

EvaluationResult evaluate(const NavMdp& mdp, const ShortestPaths& distances, const Policy& policy)
{
  return evaluate(mdp, distances, total(policy));
}

Policy oraclePolicy(const ShortestPaths& distances)
{
  return [&distances](int state, int goal) { return distances.firstAction(state, goal); };
}
}  // namespace lifelong_nav
