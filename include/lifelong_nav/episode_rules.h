/// @file episode_rules.h
/// The trainer's episode rules (docs/dqn.md, "The trainer's parts"): where an episode starts and heads, the reward a
/// stored move carries (eq. 8, markov rewards, hindsight copies), how an episode's moves reach the replay, and the
/// schedules of ε (eq. 5) and α (learning-rate decay).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "lifelong_nav/dqn_config.h"
#include "lifelong_nav/mdp.h"
#include "lifelong_nav/replay_buffer.h"
#include "lifelong_nav/return_bound.h"
#include "lifelong_nav/rng.h"

namespace lifelong_nav
{
class DqnAgent;

/// The reward a stored move that reaches neither its goal nor U carries: eq. 8's step reward (weighted by the move's
/// length on a graph map, NavMdp::stepReward). The one function of (state, action) that markov rewards take it from;
/// relabelled copies take theirs from the MDP's rewards as well.
float stepReward(const NavMdp& mdp, int state, int action);

/// `t` relabelled for `goal`: reward and done follow from s′ (eq. 8); the revisit penalty only when `revisit`.
Transition relabelled(const NavMdp& mdp, const Transition& t, int goal, bool revisit);

/// The move `a` from `state` towards `goal` with outcome `r`, as the replay stores it. `revisit`: the stored reward
/// is eq. 8's revisit penalty (with markov_rewards the step reward stands in for it, and `revisit` is false).
Transition storedMove(const NavMdp& mdp, const DqnConfig& c, int state, int goal, Action a, const StepResult& r,
                      bool& revisit);

/// The other goals a stored move is relabelled for (her_goals): -1 every goal but its own and its state's; K > 0: K
/// uniform draws from G, those two skipped; none for the single-goal network.
void hindsightGoals(const NavMdp& mdp, const DqnConfig& c, const Transition& t, Rng& rng, std::vector<int>& goals);

/// ε per episode (eq. 5, floored at ε_min) and α per episode (lr_decay_episodes).
class EpisodeSchedule
{
public:
  explicit EpisodeSchedule(const DqnConfig& c);
  /// Per-episode ε factor: epsilon_decay when given, else eq. 5 over epsilon_decay_episodes (or all episodes).
  double decay() const
  {
    return decay_;
  }
  /// ε of the episode after one that used `epsilon`.
  double next(double epsilon) const;
  bool decaysLearningRate() const
  {
    return lr_decay_episodes_ > 0;
  }
  /// α0 / (1 + max(0, episode − E) / T), E the episode at which ε's schedule ends (1-based `episode`).
  double learningRate(int episode) const;

private:
  double decay_, epsilon_min_, lr0_;
  int lr_decay_episodes_, epsilon_end_;
};

/// Where episodes start and head: (start, goal) uniform by NavMdp::sampleStartGoal, or Table 1's fixed goal from
/// a uniform start of {Home} ∪ G other than it.
class EpisodeStarts
{
public:
  EpisodeStarts(const NavMdp& mdp, const DqnConfig& c);
  std::pair<int, int> draw(Rng& rng) const;

private:
  const NavMdp* mdp_;
  int fixed_goal_;
  std::vector<int> single_starts_;
};

/// How an episode's moves reach the replay: at once, each with its hindsight copies; or, with the return bound, all
/// at the end of the episode, each copy with its horizon (return_bound.h).
class MoveStore
{
public:
  MoveStore(const NavMdp& mdp, const DqnConfig& c, DqnAgent& agent);
  /// A move of the episode in progress (storedMove()).
  void add(const Transition& t, bool revisit, Rng& rng);
  /// The episode has ended.
  void endEpisode(Rng& rng);

private:
  void store(const Transition& t, bool revisit, int step, Rng& rng);
  const NavMdp* mdp_;
  const DqnConfig* config_;
  DqnAgent* agent_;
  bool defer_;  ///< return bound: moves wait for the episode's end
  WalkHorizons horizons_;
  std::vector<Transition> walk_;
  std::vector<int> goals_;
};
}  // namespace lifelong_nav
