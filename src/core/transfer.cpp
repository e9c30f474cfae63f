#include "lifelong_nav/transfer.h"

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "lifelong_nav/exceptions.h"

namespace lifelong_nav
{
StateMatching::StateMatching(const TopoMap& source, const TopoMap& target, const MatchOptions& options)
{
  const int n = target.numStates();
  to_source_.assign(static_cast<size_t>(n), -1);
  goal_to_source_.assign(static_cast<size_t>(n), -1);
  std::vector<char> used(static_cast<size_t>(source.numStates()), 0);

  // By name; "U" finds the source's unknown state, so U always matches U.
  for (int t = 0; t < n; ++t)
  {
    const int s = source.find(target.stateName(t));
    if (s >= 0)
    {
      to_source_[static_cast<size_t>(t)] = s;
      used[static_cast<size_t>(s)] = 1;
    }
  }
  // By position (beyond the paper): a renamed place keeps its coordinates. Greedy in target file order, nearest
  // unmatched source node, so the result does not depend on anything but the two files.
  if (options.by_position)
  {
    for (int t = 0; t < target.numNodes(); ++t)
    {
      if (to_source_[static_cast<size_t>(t)] >= 0)
        continue;
      const TopoNode& tn = target.node(t);
      int best = -1;
      double best_d = std::numeric_limits<double>::infinity();
      for (int s = 0; s < source.numNodes(); ++s)
      {
        if (used[static_cast<size_t>(s)])
          continue;
        const TopoNode& sn = source.node(s);
        const double d = std::hypot(sn.x - tn.x, sn.y - tn.y);
        if (d <= options.position_tolerance && d < best_d)
        {
          best = s;
          best_d = d;
        }
      }
      if (best >= 0)
      {
        to_source_[static_cast<size_t>(t)] = best;
        used[static_cast<size_t>(best)] = 1;
        ++matched_by_position_;
      }
    }
  }
  for (int t = 0; t < n; ++t)
  {
    const int s = to_source_[static_cast<size_t>(t)];
    if (s < 0)
      continue;
    ++matched_;
    if (t != target.unknownState())
      ++matched_nodes_;
    if (target.goalIndex(t) >= 0 && source.goalIndex(s) >= 0)
      goal_to_source_[static_cast<size_t>(t)] = s;
  }
}

void requireSharedStates(const StateMatching& matching, const TopoMap& source, const TopoMap& target)
{
  if (matching.matchedNodes() == 0)
    throw MapError("target map '" + target.name() + "' (" + target.source() + ") has no state in common with source map '" +
                   source.name() + "' (" + source.source() + "): nothing to transfer");
}

const char* toString(TransferVariant v)
{
  switch (v)
  {
    case TransferVariant::None:
      return "none";
    case TransferVariant::NoBeta:
      return "no-beta";
    case TransferVariant::ConstantBeta:
      return "constant-beta";
    case TransferVariant::BetaDecay:
      return "beta-decay";
  }
  return "?";
}

TransferVariant transferVariantFromString(const std::string& name)
{
  for (TransferVariant v : { TransferVariant::None, TransferVariant::NoBeta, TransferVariant::ConstantBeta,
                             TransferVariant::BetaDecay })
    if (name == toString(v))
      return v;
  throw ArgumentError("unknown transfer variant '" + name + "' (expected none, no-beta, constant-beta or beta-decay)");
}

BetaDecaySchedule makeBetaSchedule(TransferVariant variant, double beta0, int decay_episodes, double beta_min)
{
  switch (variant)
  {
    case TransferVariant::None:
      return BetaDecaySchedule::constant(0.0);
    case TransferVariant::NoBeta:
      return BetaDecaySchedule::constant(1.0);
    case TransferVariant::ConstantBeta:
      return BetaDecaySchedule::constant(beta0);
    case TransferVariant::BetaDecay:
      return BetaDecaySchedule(beta0, decay_episodes, beta_min);
  }
  throw ArgumentError("invalid transfer variant");
}

ActionMapping::ActionMapping()
{
  for (int a = 0; a < kNumActions; ++a)
    map_[static_cast<size_t>(a)] = actionFromString(toString(static_cast<Action>(a)));
}

ActionMapping::ActionMapping(const TopoMap& source, const TopoMap& target) : ActionMapping()
{
  if (source.isGraph() || target.isGraph())
  {
    source_ = &source;
    target_ = &target;
  }
}

bool ActionMapping::operator()(int source_state, Action source_action, int target_state, Action* out) const
{
  if (!source_)
  {
    *out = map_[static_cast<size_t>(source_action)];
    return true;
  }
  const std::vector<int>& from = source_->slots(source_state);
  const size_t a = static_cast<size_t>(source_action);
  const int id = a < from.size() ? from[a] : -1;
  const std::vector<int>& to = target_->slots(target_state);
  if (id < 0)  // into U in the source: the target's first action without an edge, if it has one
  {
    for (int k = 0; k < target_->numActions(); ++k)
      if (static_cast<size_t>(k) >= to.size() || to[static_cast<size_t>(k)] < 0)
      {
        *out = static_cast<Action>(k);
        return true;
      }
    return false;
  }
  const int there = target_->find(source_->node(source_->edges()[static_cast<size_t>(id)].other(source_state)).name);
  for (size_t k = 0; k < to.size(); ++k)
    if (to[k] >= 0 && target_->edges()[static_cast<size_t>(to[k])].other(target_state) == there)
    {
      *out = static_cast<Action>(k);
      return true;
    }
  return false;
}

EeeStepChooser::EeeStepChooser(StateMatching matching, Policy source_policy, BetaDecaySchedule schedule,
                               ActionMapping actions)
  : matching_(std::move(matching))
  , source_policy_(std::move(source_policy))
  , schedule_(std::move(schedule))
  , actions_(std::move(actions))
  , beta_(schedule_.value(0))
{
  if (!source_policy_ && schedule_.initial() > 0.0)
    throw ArgumentError("a transfer with beta > 0 needs a source policy");
}

void EeeStepChooser::beginEpisode(int episode)
{
  beta_ = schedule_.value(episode);
}

bool EeeStepChooser::sourceAction(int target_state, int target_goal_state, Action* out) const
{
  const int s = matching_.sourceState(target_state);
  const int g = matching_.sourceGoalState(target_goal_state);
  if (s < 0 || g < 0 || !source_policy_)
    return false;
  return actions_(s, source_policy_(s, g), target_state, out);
}

bool EeeStepChooser::experience(int target_state, int target_goal_state, Rng& rng, Action* out) const
{
  if (beta_ <= 0.0)
    return false;
  const int s = matching_.sourceState(target_state);
  const int g = matching_.sourceGoalState(target_goal_state);
  if (s < 0 || g < 0 || !source_policy_)
    return false;
  // β = 1 takes the source action without a draw; otherwise one uniform draw decides.
  if (beta_ < 1.0 && !(rng.uniform() < beta_))
    return false;
  return actions_(s, source_policy_(s, g), target_state, out);
}

double sourceSuccessOnTarget(const TopoMap& target, const StateMatching& matching, const Policy& source_policy,
                             const ActionMapping& actions)
{
  const NavMdp mdp(target);
  // The source's action for the matched (state, goal); none where the target state or goal has no counterpart.
  const PartialPolicy mapped = [&](int s, int goal, Action* a) {
    const int source_state = matching.sourceState(s);
    const int source_goal = matching.sourceGoalState(goal);
    if (source_state < 0 || source_goal < 0)
      return false;
    return actions(source_state, source_policy(source_state, source_goal), s, a);
  };
  return evaluate(mdp, ShortestPaths(target), mapped).testSuccessRate();
}
}  // namespace lifelong_nav
