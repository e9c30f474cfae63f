// The trainer's exploration policy and the registry of its rules (exploration.h).
#include "lifelong_nav/exploration.h"

#include "lifelong_nav/dqn.h"

namespace lifelong_nav
{
// The rules, each in its own src/core/exploration_<name>.cpp.
std::unique_ptr<ExplorationRule> makeSafeExploration(const ExplorationView& view);
std::unique_ptr<ExplorationRule> makeUnreachedExploration(const ExplorationView& view);
std::unique_ptr<ExplorationRule> makeLoopBreaking(const ExplorationView& view);
std::unique_ptr<ExplorationRule> makeUntriedExploration(const ExplorationView& view);

const std::vector<ExplorationEntry>& explorationRules()
{
  static const std::vector<ExplorationEntry> rules = {
    { "explore_safe", "explore-safe", "0|1: safe exploration, random actions skip moves already seen to end in U",
      makeSafeExploration, true },
    { "explore_unreached", "explore-unreached",
      "0|1: an episode whose goal no move has reached yet explores at every step", makeUnreachedExploration },
    { "break_loops", "break-loops",
      "0|1: a training walk's greedy move known to lead back to where it was yields to the next", makeLoopBreaking },
    { "explore_untried", "explore-untried", "0|1: random actions prefer moves this run has never made from the state",
      makeUntriedExploration },
  };
  return rules;
}

RunMemory::RunMemory(const TopoMap& map)
  : map_(&map)
  , actions_(map.numActions())
  , moved_to_(static_cast<size_t>(map.numActions()) * map.numStates(), -1)
  , reached_(map.goals().size(), 0)
{}

void RunMemory::record(int state, Action a, int next)
{
  moved_to_[static_cast<size_t>(actions_) * static_cast<size_t>(state) + static_cast<size_t>(a)] = next;
  const int j = map_->goalIndex(next);
  if (j >= 0 && !reached_[static_cast<size_t>(j)])
  {
    reached_[static_cast<size_t>(j)] = 1;
    ++goals_reached_;
  }
}

bool RunMemory::reached(int goal_state) const
{
  const int j = map_->goalIndex(goal_state);
  return j >= 0 && reached_[static_cast<size_t>(j)];
}

ExplorationPolicy::ExplorationPolicy(const DqnConfig& c, const ExplorationView& view) : view_(view)
{
  for (const ExplorationEntry& e : explorationRules())
    if (c.explores(e.key))
      rules_.push_back(e.make(view_));
}

double ExplorationPolicy::episodeEpsilon(int goal, double scheduled) const
{
  double epsilon = scheduled;
  for (const auto& rule : rules_)
    epsilon = rule->episodeEpsilon(goal, epsilon);
  return epsilon;
}

Action ExplorationPolicy::choose(const Episode& walk, double epsilon, Rng& rng, bool& explored) const
{
  explored = rng.uniform() < epsilon;
  if (!explored)
  {
    Action a = view_.agent->greedy(walk.state(), walk.goal());
    for (const auto& rule : rules_)
      a = rule->greedyMove(walk, a);
    return a;
  }
  const int actions = view_.mdp->numActions();
  uint8_t excluded[kMaxActions] = {};
  for (const auto& rule : rules_)
    rule->excludeRandom(walk.state(), excluded);
  Action open[kMaxActions];
  uint32_t n = 0;
  for (int a = 0; a < actions; ++a)
    if (!excluded[a])
      open[n++] = static_cast<Action>(a);
  if (n > 0)
    return open[rng.below(n)];
  return static_cast<Action>(rng.below(static_cast<uint32_t>(actions)));
}
}  // namespace lifelong_nav
