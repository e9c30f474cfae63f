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
/// A = (left, right, forward, backward); left/right/forward share their values with Branch.
enum class Action
{
  Left = 0,
  Right = 1,
  Forward = 2,
  Backward = 3
};
constexpr int kNumActions = 4;

const char* toString(Action a);
/// Parse "left", "right", "forward", "backward"; throws ArgumentError otherwise.
Action actionFromString(const std::string& name);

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
  bool done() const
  {
    return terminal || truncated;
  }
};

class NavMdp
{
public:
  explicit NavMdp(const TopoMap& map, Rewards rewards = Rewards());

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

  /// Deterministic transition: the child on the branch, the parent for backward, U when there is no edge.
  /// U is absorbing.
  int transition(int s, Action a) const
  {
    return next_[static_cast<size_t>(s)][static_cast<size_t>(a)];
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
  const TopoMap* map_;
  Rewards rewards_;
  std::vector<std::array<int, kNumActions>> next_;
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
