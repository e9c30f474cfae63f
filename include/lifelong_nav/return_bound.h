/// @file return_bound.h
/// The return bound of the target rule (docs/dqn.md, "Large maps"): a stored move's target is at least the
/// discounted return its episode got from that move to the move's goal, when the episode reached that goal later.
/// Two halves: WalkHorizons, on the episode side, finds for every move and goal the steps to the goal along the
/// episode's later moves (Transition::horizon); ReturnBound, on the target side, raises the target to the return of
/// that many steps. On a graph map, whose steps last their edge's length (docs/mdp.md), the horizon is that length
/// instead, in 1/kMetricHorizonUnits of the mean edge length, each move's duration rounded up: a longer route has a
/// lower return, so the rounding keeps the bound below the return the walk really got.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "lifelong_nav/mdp.h"
#include "lifelong_nav/replay_buffer.h"

namespace lifelong_nav
{
/// Units of a graph map's horizon per mean edge length (a horizon of 65535 units is 1023 mean edges).
constexpr int kMetricHorizonUnits = 64;

/// The target side. On a tree map bound(1) = R_goal, bound(n) = r_step + γ bound(n − 1) (with markov rewards every
/// step of the walk pays the step reward). On a graph map a route of length L mean edges returns
/// R_step (1 − γ^L) / (1 − γ) + γ^L R_goal (NavMdp::goalReward), so bound(h) is that at L = h / kMetricHorizonUnits.
class ReturnBound
{
public:
  ReturnBound(const NavMdp& mdp, double gamma);
  /// `y` raised to bound(horizon) when horizon ≥ 2 on a tree map (1 is the move into the goal itself) and ≥ 1 on
  /// a graph map (its bound is below that move's own reward); 0: never reached.
  void apply(uint16_t horizon, float& y) const
  {
    const size_t n = horizon < bound_.size() ? horizon : bound_.size() - 1;
    if (n >= first_ && bound_[n] > y)
      y = bound_[n];
  }
  float bound(size_t n) const
  {
    return bound_.at(n);
  }

private:
  std::vector<float> bound_;  ///< bound_[n] for n ≤ the step limit (a tree map) or for every uint16 (a graph map)
  size_t first_ = 2;          ///< the smallest horizon the bound applies to
};

/// The episode side: the horizon of every move of a finished walk for every goal. Without shortcuts, the steps the
/// walk took from the move to the goal's first arrival after it; with shortcuts, the fewest steps through any of the
/// walk's later moves (its loops cut: every later move is an experienced deterministic transition, so the shorter
/// way exists; on a tree it is the exact distance). On a graph map, the same in length units (kMetricHorizonUnits).
class WalkHorizons
{
public:
  WalkHorizons(const NavMdp& mdp, bool shortcuts);
  /// Horizons of `walk` (the episode's moves in order).
  void compute(const std::vector<Transition>& walk);
  /// Horizon of move `step` for `goal_state` (0 if the walk never got there after it, or not a goal), at most 65535
  /// steps on a tree map; on a graph map 0 as well when the length is over 65535 units.
  uint16_t of(size_t step, int goal_state) const;

private:
  const NavMdp* mdp_;
  bool shortcuts_;
  std::vector<int32_t> cost_;      ///< |S| x |A|: a move's horizon units, 1 on a tree map
  std::vector<int32_t> horizons_;  ///< steps x |G|: horizon of move t for goal j, 0 if the episode never got there
  std::vector<int32_t> best_;      ///< |S| x |G|: fewest steps from a state to goal j through later moves (shortcuts)
};
}  // namespace lifelong_nav
