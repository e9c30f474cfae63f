#include "lifelong_nav/mdp.h"

#include <cmath>

namespace lifelong_nav
{
const char* toString(Action a)
{
  static const char* const kSlots[] = {"slot0", "slot1", "slot2", "slot3", "slot4", "slot5", "slot6", "slot7",
                                       "slot8", "slot9", "slot10", "slot11", "slot12", "slot13", "slot14", "slot15"};
  static_assert(sizeof(kSlots) / sizeof(kSlots[0]) >= kMaxActions, "a name for every slot");
  if (static_cast<int>(a) >= kNumActions && static_cast<int>(a) < kMaxActions)
    return kSlots[static_cast<int>(a)];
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
  for (int a = 0; a < kMaxActions; ++a)
    if (name == toString(static_cast<Action>(a)))
      return static_cast<Action>(a);
  throw ArgumentError("unknown action '" + name + "' (left, right, forward, backward, or slot4 to slot" +
                      std::to_string(kMaxActions - 1) + " on a graph map)");
}

NavMdp::NavMdp(const TopoMap& map, Rewards rewards, double gamma)
  : map_(&map), rewards_(rewards), gamma_(gamma), num_actions_(map.numActions()), metric_(map.isGraph())
{
  if (!(gamma >= 0.0 && gamma <= 1.0))
    throw ArgumentError("MDP: gamma must be in [0, 1], got " + std::to_string(gamma));
  const int u = map.unknownState();
  const size_t cells = static_cast<size_t>(map.numStates()) * static_cast<size_t>(num_actions_);
  next_.assign(cells, u);
  edge_.assign(cells, -1);
  duration_.assign(cells, 1.0);
  discount_.assign(cells, gamma);
  weight_.assign(cells, 1.0);
  double mean = 0.0;
  for (const TopoEdge& e : map.edges())
    mean += e.length;
  mean = map.edges().empty() ? 1.0 : mean / static_cast<double>(map.edges().size());
  for (int s = 0; s < map.numNodes(); ++s)
  {
    const std::vector<int>& slots = map.slots(s);
    for (size_t a = 0; a < slots.size(); ++a)
    {
      const int id = slots[a];
      if (id < 0)
        continue;
      const size_t i = index(s, static_cast<Action>(a));
      const TopoEdge& e = map.edges()[static_cast<size_t>(id)];
      next_[i] = e.other(s);
      edge_[i] = id;
      if (!metric_)
        continue;
      const double rho = e.length / mean;
      duration_[i] = rho;
      discount_[i] = std::pow(gamma, rho);
      weight_[i] = gamma < 1.0 ? (1.0 - discount_[i]) / (1.0 - gamma) : rho;
    }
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
  if (static_cast<int>(a) < 0 || static_cast<int>(a) >= mdp_->numActions())
    throw ArgumentError("action " + std::to_string(static_cast<int>(a)) + " out of range: the map has " +
                        std::to_string(mdp_->numActions()) + " actions");
  StepResult r;
  r.next = mdp_->transition(state_, a);
  const Rewards& rw = mdp_->rewards();
  ++steps_;
  if (r.next == goal_)
  {
    r.reward = mdp_->goalReward(state_, a);
    r.terminal = true;
  }
  else if (r.next == mdp_->map().unknownState())
  {
    r.reward = rw.unknown;
    r.terminal = true;
  }
  else if (visited_[static_cast<size_t>(r.next)])
  {
    r.revisit = true;
    r.reward = mdp_->stepReward(state_, a, true);
  }
  else
  {
    r.reward = mdp_->stepReward(state_, a, false);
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
