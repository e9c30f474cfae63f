/// @file dqn_config.h
/// Everything a training run depends on (docs/dqn.md, "The trainer's parts"). The recipes of config/profiles/ fill
/// it (profiles.h, docs/profiles.md); each part of the trainer reads the fields it names.
#pragma once

#include <cstddef>
#include <set>
#include <string>

#include "lifelong_nav/adam.h"

namespace lifelong_nav
{
struct DqnConfig
{
  std::string profile = "paper";  ///< the profile's name as asked for (a recipe's `name`)
  /// The recipe the profile resolved to (`fast` on a map of 200 states or more: "fast_large"; a file given as
  /// `--profile FILE`: its path) and why ("333 states; at least 200"; empty when no size rule decided).
  /// describeConfig() records them when the recipe is not the profile itself.
  std::string recipe, recipe_reason;
  int hidden = 0;       ///< h of both hidden layers
  int episodes = 0;     ///< training episodes
  double gamma = 0.95;  ///< discount
  AdamConfig adam;      ///< α = 0.001
  int batch_size = 32;
  size_t replay_capacity = 50000;  ///< transitions kept
  int learning_starts = 32;        ///< transitions in the buffer before the first update
  int updates_per_step = 1;        ///< gradient steps per environment step
  double epsilon_initial = 1.0;
  double epsilon_min = 0.1;
  /// Episodes over which ε decays from initial to min by eq. 5 (0: `episodes`). ε then stays at min.
  int epsilon_decay_episodes = 0;
  /// Per-episode ε factor given directly (Fig. 9's exponent sweep); 0: from eq. 5 as above.
  double epsilon_decay = 0.0;

  // Beyond the paper (all off in `paper`).
  // Target rule (target_rule.h).
  bool double_dqn = false;       ///< a* from the online net, its value from the target net
  int target_update_period = 0;  ///< updates between hard target-network copies; 0: bootstrap from the online net
  /// Return bound (`--return-bound`, return_bound.h): the target of a stored move is at least the discounted return
  /// the episode itself got from that move to the move's goal, when it reached that goal later. Needs
  /// markov_rewards (every step then pays the same, so that return is a lower bound of Q*).
  bool return_bound = false;
  /// Shortcut bound (`--bound-shortcuts`, with return_bound): the horizon is the fewest steps through the episode's
  /// later moves, its loops cut (docs/dqn.md, "Large maps").
  bool bound_shortcuts = false;

  // Replay sampler (replay_sampler.h) and what is stored (episode_rules.h).
  int her_goals = 0;  ///< hindsight relabelling: extra goals per transition (-1: every goal)
  /// Dead-end replay (`--dead-end-samples K`): K samples of every batch are a (state, action) this run has seen lead
  /// to U, with a goal drawn uniformly from G (reward −100, done).
  int dead_end_samples = 0;
  /// Markov rewards (`--markov-rewards`): stored moves carry the step reward where the episode paid eq. 8's revisit
  /// penalty, which the (s, g) input cannot see (docs/dqn.md, "Scale"). The episode's own reward is unchanged.
  bool markov_rewards = false;

  // Exploration policy (exploration.h): the keys of the exploration rules that are on ("explore_safe", ...), each
  // a rule registered in src/core/exploration.cpp with its option.
  std::set<std::string> exploration;
  bool explores(const std::string& key) const
  {
    return exploration.count(key) > 0;
  }

  // Episode rules (episode_rules.h).
  /// Learning-rate decay (`--lr-decay-episodes T`): once ε has reached its minimum (episode E),
  /// α = α0 / (1 + (episode − E) / T). 0: α stays α0.
  int lr_decay_episodes = 0;
  bool sparse_adam = false;        ///< lazy Adam for the W1 columns (moments of untouched columns not decayed)
  bool stop_when_optimal = false;  ///< stop at the first evaluation with 100 % success and optimal paths
  int eval_every = 0;              ///< evaluate the greedy policy every N episodes (0: never during training)
  /// Keep the best (`--keep-best`): the run ends with the network of its best evaluation (most optimal routes, then
  /// test success), where a later one was worse; the last when none was better (docs/dqn.md, "Graph maps").
  bool keep_best = false;

  /// Single-goal network of Table 1 (input one-hot(s) only, n = |S|, every episode heads for this state). -1: off.
  int fixed_goal = -1;
};
}  // namespace lifelong_nav
