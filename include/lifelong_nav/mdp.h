/// @file mdp.h
/// The navigation MDP of docs/mdp.md (paper eq. 1, 6, 8) over a TopoMap.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "lifelong_nav/rng.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// A tree map's A = (left, right, forward, backward); left/right/forward share their values with Branch. On a graph
/// map action k is a node's k-th edge slot (TopoMap::slots, docs/mdp.md), 0 <= k < NavMdp::numActions().
enum class Action
{
  Left = 0,
  Right = 1,
  Forward = 2,
  Backward = 3
};
/// Actions of a tree map (the paper's four).
constexpr int kNumActions = 4;
/// Most actions of any map: a graph map's slots, at most kMaxDegree. Sizes the per-state scratch arrays.
constexpr int kMaxActions = kMaxDegree > kNumActions ? kMaxDegree : kNumActions;

/// "left", "right", "forward", "backward" for the tree's actions, "slot4" ... for a graph map's higher slots.
const char* toString(Action a);
/// Parse "left", "right", "forward", "backward"; throws ArgumentError otherwise.
Action actionFromString(const std::string& name);
/// The discount γ of the paper (Table 2) and both profiles: the default of NavMdp's step weights.
constexpr double kPaperGamma = 0.95;

/// Rewards of eq. 8.
struct Rewards
{
  double goal = 100.0;     ///< reaching the goal
  double unknown = -100.0; ///< reaching U
  double revisit = -10.0;  ///< entering a node already visited this episode
  double step = -1.0;      ///< any other move
};

/// Outcome of one step.
struct StepResult
{
  int next = -1;           ///< s'
  double reward = 0.0;
  bool terminal = false;   ///< s' is the goal or U: no bootstrap from s'
  bool truncated = false;  ///< the step limit |S| was reached at a non-terminal s': bootstrap from s'
  bool revisit = false;    ///< s' was visited before in this episode and is not terminal: the revisit penalty was paid
  bool done() const
  {
    return terminal || truncated;
  }
};

class NavMdp
{
public:
  /// `gamma` only matters on a graph map, whose steps last their edge's length (below); the trainer builds its MDP
  /// with its configuration's γ.
  explicit NavMdp(const TopoMap& map, Rewards rewards = Rewards(), double gamma = kPaperGamma);

  const TopoMap& map() const
  {
    return *map_;
  }
  const Rewards& rewards() const
  {
    return rewards_;
  }
  int numStates() const
  {
    return map_->numStates();
  }
  int numGoals() const
  {
    return map_->numGoals();
  }
  /// n = |S| + |G|.
  int inputSize() const
  {
    return numStates() + numGoals();
  }
  /// Step limit of an episode: |S| steps (revisits counted).
  int maxSteps() const
  {
    return numStates();
  }
  /// Actions per state: 4 on a tree map, the largest degree on a graph map.
  int numActions() const
  {
    return num_actions_;
  }
  /// Whether steps cost their edge's length (a graph map, docs/mdp.md) rather than one each (a tree map, eq. 8).
  bool metric() const
  {
    return metric_;
  }
  /// γ the step weights were computed for.
  double gamma() const
  {
    return gamma_;
  }

  /// Deterministic transition: on a tree map the child on the branch, the parent for backward; on a graph map the
  /// far end of the slot's edge; U when there is no edge. U is absorbing.
  int transition(int s, Action a) const
  {
    return next_[index(s, a)];
  }
  /// The edge an action takes from s, or -1 (it leads to U).
  int edgeOf(int s, Action a) const
  {
    return edge_[index(s, a)];
  }
  /// Duration ρ of a step in mean edge lengths: edge length / mean edge length on a graph map, 1 on a tree map and
  /// for a move into U.
  double duration(int s, Action a) const
  {
    return duration_[index(s, a)];
  }
  /// Discount of a step, γ^ρ (γ on a tree map): the semi-Markov discount of a move that lasts ρ.
  double discount(int s, Action a) const
  {
    return discount_[index(s, a)];
  }
  /// Weight of a step's cost, (1 − γ^ρ) / (1 − γ) (ρ when γ = 1; 1 on a tree map): the step and revisit rewards of
  /// eq. 8 accrue at their rate for the step's duration, so a route's return falls strictly with its length
  /// (docs/mdp.md).
  double stepWeight(int s, Action a) const
  {
    return weight_[index(s, a)];
  }
  /// Reward of a step into a node that is neither the goal nor U (eq. 8): R_step, or R_revisit into a node the episode
  /// has visited; on a graph map weighted by stepWeight().
  double stepReward(int s, Action a, bool revisit) const
  {
    const double r = revisit ? rewards_.revisit : rewards_.step;
    return metric_ ? r * stepWeight(s, a) : r;
  }
  /// Reward of the step that reaches the goal: R_goal on a tree map (eq. 8). On a graph map the robot arrives at the
  /// end of the edge, so the step pays its cost and the goal's reward discounted by its duration,
  /// R_step (1 − γ^ρ) / (1 − γ) + γ^ρ R_goal: a route's return is then R_step (1 − γ^L) / (1 − γ) + γ^L R_goal for its
  /// whole duration L, which falls strictly with L (docs/mdp.md).
  double goalReward(int s, Action a) const
  {
    return metric_ ? rewards_.step * stepWeight(s, a) + discount(s, a) * rewards_.goal : rewards_.goal;
  }

  /// Indices of the two ones of the input vector for (state, goal state): {s, |S| + goalIndex(goal)}.
  std::pair<int, int> inputIndices(int s, int goal_state) const;
  /// Dense one-hot(s) ‖ one-hot(goal); `out` has inputSize() entries.
  void encode(int s, int goal_state, float* out) const;
  std::vector<float> encode(int s, int goal_state) const;

  /// Start states: {Home} ∪ G, Home first, then goals in file order.
  const std::vector<int>& startStates() const
  {
    return starts_;
  }
  /// A training (start, goal state) pair: start uniform over {Home} ∪ G, goal uniform over G, start ≠ goal.
  std::pair<int, int> sampleStartGoal(Rng& rng) const;

private:
  size_t index(int s, Action a) const
  {
    return static_cast<size_t>(s) * static_cast<size_t>(num_actions_) + static_cast<size_t>(a);
  }
  const TopoMap* map_;
  Rewards rewards_;
  double gamma_;
  int num_actions_;
  bool metric_;
  std::vector<int> next_;  ///< |S| x numActions()
  std::vector<int> edge_;
  std::vector<double> duration_, discount_, weight_;
  std::vector<int> starts_;
};

/// One episode in progress: tracks visited nodes and the step count, and applies eq. 8 and eq. 6.
class Episode
{
public:
  Episode(const NavMdp& mdp, int start, int goal_state);

  /// Take an action; throws ArgumentError when the episode is already over.
  StepResult step(Action a);

  int state() const
  {
    return state_;
  }
  int goal() const
  {
    return goal_;
  }
  int steps() const
  {
    return steps_;
  }
  bool done() const
  {
    return done_;
  }
  /// Whether the episode ended at the goal.
  bool reachedGoal() const
  {
    return state_ == goal_;
  }
  double totalReward() const
  {
    return total_reward_;
  }
  /// Whether this episode has been at state `s` (the start counts).
  bool visited(int s) const
  {
    return visited_[static_cast<size_t>(s)] != 0;
  }
  /// States visited in order, the start first.
  const std::vector<int>& path() const
  {
    return path_;
  }

private:
  const NavMdp* mdp_;
  int state_;
  int goal_;
  int steps_ = 0;
  bool done_ = false;
  double total_reward_ = 0.0;
  std::vector<char> visited_;
  std::vector<int> path_;
};
}  // namespace lifelong_nav
