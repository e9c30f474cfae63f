/// @file exploration.h
/// The trainer's exploration policy (docs/dqn.md, "The trainer's parts"): ε-greedy over the agent's values, and the
/// exploration rules a configuration turns on, applied in the order of their registration. Each rule is one file,
/// src/core/exploration_<name>.cpp, and one entry of explorationRules() (src/core/exploration.cpp), which also makes
/// its option (`--<option> 0|1`) and its describeConfig() key. A rule may set an episode's ε, keep actions out of the
/// ε-random draw, or replace the greedy move of a training walk; evaluation stays plain greedy.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "lifelong_nav/dqn_config.h"
#include "lifelong_nav/mdp.h"
#include "lifelong_nav/rng.h"

namespace lifelong_nav
{
class DqnAgent;

/// What this run has experienced: where each move it made led, and which destinations some move reached.
class RunMemory
{
public:
  explicit RunMemory(const TopoMap& map);
  /// A move the run made.
  void record(int state, Action a, int next);
  /// s′ of (state, a) when the run has made it, else -1.
  int movedTo(int state, int a) const
  {
    return moved_to_[static_cast<size_t>(actions_) * static_cast<size_t>(state) + static_cast<size_t>(a)];
  }
  /// Whether some move reached destination `goal_state`.
  bool reached(int goal_state) const;
  int goalsReached() const
  {
    return goals_reached_;
  }

private:
  const TopoMap* map_;
  int actions_;                    ///< the map's actions per state
  std::vector<int32_t> moved_to_;  ///< |S| x actions, -1 never made
  std::vector<uint8_t> reached_;   ///< |G|
  int goals_reached_ = 0;
};

/// What a rule may read: the agent (its values, the dead ends its replay has seen) and the run's own moves. None
/// reads the map's transitions, distances or an oracle.
struct ExplorationView
{
  const NavMdp* mdp;
  const DqnAgent* agent;
  const RunMemory* run;
};

class ExplorationRule
{
public:
  virtual ~ExplorationRule() = default;
  /// The ε of an episode towards `goal`, given the one before this rule (the schedule's, eq. 5).
  virtual double episodeEpsilon(int goal, double epsilon) const
  {
    (void)goal;
    return epsilon;
  }
  /// Marks (sets to 1) actions from `state` the ε-random draw skips (`excluded` has the map's numActions() flags);
  /// the draw is uniform over all when every one is marked.
  virtual void excludeRandom(int state, uint8_t* excluded) const
  {
    (void)state;
    (void)excluded;
  }
  /// The move a training walk takes where ε-greedy chose `greedy` greedily.
  virtual Action greedyMove(const Episode& walk, Action greedy) const
  {
    (void)walk;
    return greedy;
  }
};

/// One registered rule: `key` in DqnConfig::exploration and describeConfig(), `option` on the command line and in
/// recipes, `make` builds it.
struct ExplorationEntry
{
  const char* key;
  const char* option;
  const char* help;
  std::unique_ptr<ExplorationRule> (*make)(const ExplorationView& view);
  /// describeConfig() names it also when off ("explore_safe:0"; the others only when on).
  bool described_when_off = false;
};
/// Every rule, in the order they apply.
const std::vector<ExplorationEntry>& explorationRules();

/// ε-greedy with the configuration's rules.
class ExplorationPolicy
{
public:
  ExplorationPolicy(const DqnConfig& c, const ExplorationView& view);
  /// ε of an episode towards `goal` whose scheduled ε is `scheduled`.
  double episodeEpsilon(int goal, double scheduled) const;
  /// The action of `walk`'s next step: random with probability ε (over the actions no rule excludes), else greedy
  /// (as the rules replace it). `explored`: whether it was the random one.
  Action choose(const Episode& walk, double epsilon, Rng& rng, bool& explored) const;

private:
  ExplorationView view_;
  std::vector<std::unique_ptr<ExplorationRule>> rules_;
};
}  // namespace lifelong_nav
