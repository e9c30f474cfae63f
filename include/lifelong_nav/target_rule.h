/// @file target_rule.h
/// The trainer's target rule (docs/dqn.md, "The trainer's parts"): the bootstrap value V(s′) of eq. 4's target
/// y = r + d · V(s′). Online bootstrap (the paper's reading: max_a′ Q(s′, a′) of the network being trained), a
/// target network (a hard copy every `target_update_period` updates) and double DQN (a* from the online network,
/// its value from the target network). The bounds (return_bound.h) and the per-sample discount d
/// (bootstrapDiscount()) are applied by the agent after V.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "lifelong_nav/aligned_buffer.h"
#include "lifelong_nav/dqn_config.h"
#include "lifelong_nav/mdp.h"
#include "lifelong_nav/mlp.h"
#include "lifelong_nav/replay_buffer.h"

namespace lifelong_nav
{
/// max over the `num_actions` values q[a], with greedyAction()'s tie rule (the lowest index).
float maxValue(const float* q, int num_actions = kNumActions);

class TargetRule
{
public:
  virtual ~TargetRule() = default;
  /// Whether values() reads the online network's Q(s′, ·); the agent then forwards the s′ columns with s in one
  /// pass of the online network.
  virtual bool usesOnlineNext() const = 0;
  /// V(s′) of `count` samples into `out`: `online_q` their online Q(s′, ·) (the network's outputs per sample, null unless
  /// usesOnlineNext()), `hot0`/`hot1` their inputs (`hot1` null for the single-goal network).
  virtual void values(const float* online_q, const int* hot0, const int* hot1, int count, float* out) = 0;
  /// After gradient step number `updates` of `online`.
  virtual void afterUpdate(const Mlp& online, int64_t updates)
  {
    (void)online;
    (void)updates;
  }
  /// Copy `online` into the rule's own network, if it has one.
  virtual void sync(const Mlp& online)
  {
    (void)online;
  }
};

/// The rule `c` asks for: double DQN, a target network (target_update_period > 0) or the online bootstrap.
std::unique_ptr<TargetRule> makeTargetRule(const DqnConfig& c, const Mlp& online);

/// The discount of a sample's bootstrap value: γ on a tree map; on a graph map γ^ρ, ρ the duration of the sample's
/// move (NavMdp::discount, docs/mdp.md "Graph maps").
float bootstrapDiscount(const NavMdp& mdp, const DqnConfig& c, const Transition& t);
}  // namespace lifelong_nav
