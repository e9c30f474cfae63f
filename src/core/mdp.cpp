#include "lifelong_nav/mdp.h"

namespace lifelong_nav
{
const char* toString(Action a)
{
  switch (a)
  {
    case Action::Left:
      return "left";
    case Action::Right:
      return "right";
    case Action::Forward:
      return "forward";
    case Action::Backward:
      return "backward";
  }
  return "?";
}

Action actionFromString(const std::string& name)
{
  for (int a = 0; a < kNumActions; ++a)
    if (name == toString(static_cast<Action>(a)))
      return static_cast<Action>(a);
  throw ArgumentError("unknown action '" + name + "' (left, right, forward or backward)");
}

NavMdp::NavMdp(const TopoMap& map, Rewards rewards) : map_(&map), rewards_(rewards)
{
  const int u = map.unknownState();
  next_.assign(static_cast<size_t>(map.numStates()), { u, u, u, u });
  for (int s = 0; s < map.numNodes(); ++s)
  {
    auto& row = next_[static_cast<size_t>(s)];
    for (int b = 0; b < 3; ++b)
    {
      const int c = map.child(s, static_cast<Branch>(b));
      row[static_cast<size_t>(b)] = c >= 0 ? c : u;
    }
    const int p = map.parent(s);
    row[static_cast<size_t>(Action::Backward)] = p >= 0 ? p : u;
  }
  starts_.push_back(map.home());
  for (int g : map.goals())
    starts_.push_back(g);
}

std::pair<int, int> NavMdp::inputIndices(int s, int goal_state) const
{
  const int g = map_->goalIndex(goal_state);
  if (s < 0 || s >= numStates())
    throw ArgumentError("state index " + std::to_string(s) + " out of range");
  if (g < 0)
    throw ArgumentError("state '" + map_->stateName(goal_state) + "' is not a destination");
  return { s, numStates() + g };
}

void NavMdp::encode(int s, int goal_state, float* out) const
{
  const auto idx = inputIndices(s, goal_state);
  std::fill(out, out + inputSize(), 0.0f);
  out[idx.first] = 1.0f;
  out[idx.second] = 1.0f;
}

std::vector<float> NavMdp::encode(int s, int goal_state) const
{
  std::vector<float> v(static_cast<size_t>(inputSize()));
  encode(s, goal_state, v.data());
  return v;
}

std::pair<int, int> NavMdp::sampleStartGoal(Rng& rng) const
{
  const auto& goals = map_->goals();
  if (starts_.size() < 2)
    throw ArgumentError(map_->source() + ": a map needs Home and at least one destination to sample pairs");
  // Uniform over the ordered pairs (start, goal), start != goal.
  for (;;)
  {
    const int start = starts_[rng.below(static_cast<uint32_t>(starts_.size()))];
    const int goal = goals[rng.below(static_cast<uint32_t>(goals.size()))];
    if (start != goal)
      return { start, goal };
  }
}

Episode::Episode(const NavMdp& mdp, int start, int goal_state)
  : mdp_(&mdp), state_(start), goal_(goal_state), visited_(static_cast<size_t>(mdp.numStates()), 0)
{
  if (start < 0 || start >= mdp.map().numNodes())
    throw ArgumentError("start state index " + std::to_string(start) + " is not a node of the map");
  if (mdp.map().goalIndex(goal_state) < 0)
    throw ArgumentError("goal '" + mdp.map().stateName(goal_state) + "' is not a destination");
  visited_[static_cast<size_t>(start)] = 1;
  path_.push_back(start);
  done_ = start == goal_state;
}

StepResult Episode::step(Action a)
{
  if (done_)
    throw ArgumentError("step() on an episode that is over");
  StepResult r;
  r.next = mdp_->transition(state_, a);
  const Rewards& rw = mdp_->rewards();
  ++steps_;
  if (r.next == goal_)
  {
    r.reward = rw.goal;
    r.terminal = true;
  }
  else if (r.next == mdp_->map().unknownState())
  {
    r.reward = rw.unknown;
    r.terminal = true;
  }
  else if (visited_[static_cast<size_t>(r.next)])
  {
    r.reward = rw.revisit;
  }
  else
  {
    r.reward = rw.step;
  }
  visited_[static_cast<size_t>(r.next)] = 1;
  r.truncated = !r.terminal && steps_ >= mdp_->maxSteps();
  state_ = r.next;
  path_.push_back(r.next);
  total_reward_ += r.reward;
  done_ = r.done();
  return r;
}
}  // namespace lifelong_nav
