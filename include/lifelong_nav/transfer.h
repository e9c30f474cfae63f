/// @file transfer.h
/// β-decay transfer learning (paper §IV-B, docs/transfer.md): state matching between a source and a target map, β₀
/// (eq. 7), the four variants, and the experience / exploration / exploitation (EEE) step choice.
/// ROS-free; the training loop that calls it lives in the DQN trainer.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "lifelong_nav/beta_schedule.h"
#include "lifelong_nav/evaluation.h"
#include "lifelong_nav/mdp.h"
#include "lifelong_nav/rng.h"
#include "lifelong_nav/topo_map.h"

namespace lifelong_nav
{
/// How target states find their source counterparts.
struct MatchOptions
{
  /// Also match a target node whose name is not in the source to the nearest unmatched source node within
  /// `position_tolerance` (a renamed place). Beyond the paper; off in the `paper` profile.
  bool by_position = false;
  double position_tolerance = 0.05;  ///< m
};

/// Which target states exist in the source map, and as which source state.
class StateMatching
{
public:
  StateMatching() = default;
  /// Match by name (U ↔ U), then optionally by position. Never throws for a valid pair of maps.
  StateMatching(const TopoMap& source, const TopoMap& target, const MatchOptions& options = MatchOptions());

  /// Source state of a target state, or -1 when it has no counterpart.
  int sourceState(int target_state) const
  {
    return to_source_.at(static_cast<size_t>(target_state));
  }
  /// Source state of a target goal state when it is a destination in the source too, else -1.
  int sourceGoalState(int target_goal_state) const
  {
    return goal_to_source_.at(static_cast<size_t>(target_goal_state));
  }
  /// |S_target ∩ S_source|, U included.
  int matched() const
  {
    return matched_;
  }
  /// Matched real nodes (U excluded): 0 means the maps share nothing.
  int matchedNodes() const
  {
    return matched_nodes_;
  }
  /// Target states matched by position rather than name.
  int matchedByPosition() const
  {
    return matched_by_position_;
  }
  int targetStates() const
  {
    return static_cast<int>(to_source_.size());
  }
  /// β₀ = |S_target ∩ S_source| / |S_target| (eq. 7).
  double beta0() const
  {
    return targetStates() ? static_cast<double>(matched_) / targetStates() : 0.0;
  }

private:
  std::vector<int> to_source_;
  std::vector<int> goal_to_source_;
  int matched_ = 0;
  int matched_nodes_ = 0;
  int matched_by_position_ = 0;
};

/// Throws MapError naming both maps when the target shares no node with the source (U alone does not count):
/// there is nothing to transfer.
void requireSharedStates(const StateMatching& matching, const TopoMap& source, const TopoMap& target);

/// The transfer variants of docs/transfer.md.
enum class TransferVariant
{
  None,          ///< train from scratch (the non-TL baseline): β ≡ 0
  NoBeta,        ///< the source action whenever it applies: β ≡ 1
  ConstantBeta,  ///< β ≡ β₀
  BetaDecay      ///< β from β₀ to β_min by eq. 5
};
const char* toString(TransferVariant v);
/// Parse "none", "no-beta", "constant-beta", "beta-decay"; throws ArgumentError naming the value otherwise.
TransferVariant transferVariantFromString(const std::string& name);

/// The β schedule of a variant. `decay_episodes` and `beta_min` (negative: 0.1·β₀) only matter for BetaDecay.
BetaDecaySchedule makeBetaSchedule(TransferVariant variant, double beta0, int decay_episodes,
                                   double beta_min = -1.0);

/// Source actions mapped to target actions by name. Between two tree maps both use A = left, right, forward,
/// backward and the action keeps its name (the identity, made explicit so that an action set that differs by order
/// still maps right). Where either map is a graph map (docs/mdp.md, edge slots), the action is mapped by the place it
/// leads to: the target action from the target state to the node of the name the source action reaches, or into U
/// where the source action ends in U; none when the target state has no such edge.
class ActionMapping
{
public:
  /// Between two tree maps.
  ActionMapping();
  /// Between `source` and `target`; both must outlive the mapping.
  ActionMapping(const TopoMap& source, const TopoMap& target);
  /// The target action for `source_action` taken at source state `source_state`, the agent being at target state
  /// `target_state` (the same place); false when the target has no edge to where the source action leads.
  bool operator()(int source_state, Action source_action, int target_state, Action* out) const;

private:
  const TopoMap* source_ = nullptr;
  const TopoMap* target_ = nullptr;
  std::array<Action, kNumActions> map_;
};

/// Testing success (the docs/mdp.md pairs of the target map) of the source agent's greedy policy played on the target
/// map: at every step the source action for the matched (state, goal), mapped by `actions`. A pair fails at a state
/// or goal the source does not have, at U, on a revisit (a deterministic policy then loops) or after |S| steps.
/// Beyond the paper: a β₀ that sees decisions rather than names — a turned branch keeps every name (eq. 7 gives 1)
/// but breaks the source's routes through it.
double sourceSuccessOnTarget(const TopoMap& target, const StateMatching& matching, const Policy& source_policy,
                             const ActionMapping& actions = ActionMapping());

/// The experience half of the EEE step choice of paper Algorithm 1 (docs/transfer.md).
///
/// Each step: when the current state and the goal both exist in the source map (the goal as a destination) and a
/// draw u ~ U[0, 1) is below β, the source agent's greedy action, mapped by name ("experience"); otherwise the DQN
/// trainer's own ε-greedy step on the target network ("exploration" when random, else "exploitation"), the same
/// step as training from scratch. No random number is drawn for the β test when β = 0 (variant `none`) or β = 1
/// (`no-beta`), so `none` is exactly training from scratch.
class EeeStepChooser
{
public:
  /// @param source_policy greedy policy of the source agent over *source* state indices
  EeeStepChooser(StateMatching matching, Policy source_policy, BetaDecaySchedule schedule,
                 ActionMapping actions = ActionMapping());

  /// Set β for episode k (0-based) from the schedule; call before the episode's first step.
  void beginEpisode(int episode);
  double beta() const
  {
    return beta_;
  }
  const BetaDecaySchedule& schedule() const
  {
    return schedule_;
  }
  const StateMatching& matching() const
  {
    return matching_;
  }

  /// The source agent's mapped greedy action for (target state, target goal state), when both exist in the
  /// source; returns false otherwise.
  bool sourceAction(int target_state, int target_goal_state, Action* out) const;

  /// The experience half of the choice: true (and the action) when this step takes the source action.
  bool experience(int target_state, int target_goal_state, Rng& rng, Action* out) const;

private:
  StateMatching matching_;
  Policy source_policy_;
  BetaDecaySchedule schedule_;
  ActionMapping actions_;
  double beta_;
};
}  // namespace lifelong_nav
