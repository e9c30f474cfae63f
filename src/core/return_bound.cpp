// The return bound's two halves: the bound per horizon (target side) and a walk's horizons (episode side).
#include "lifelong_nav/return_bound.h"

#include <algorithm>
#include <cmath>

namespace lifelong_nav
{
ReturnBound::ReturnBound(const NavMdp& mdp, double gamma)
{
  const Rewards& R = mdp.rewards();
  if (mdp.metric())
  {
    // bound_[h] = R_step (1 − γ^L) / (1 − γ) + γ^L R_goal at L = h / units (R_step L + R_goal when γ = 1).
    first_ = 1;
    bound_.assign(65536, 0.f);
    for (size_t h = 1; h < bound_.size(); ++h)
    {
      const double L = static_cast<double>(h) / kMetricHorizonUnits, d = std::pow(gamma, L);
      const double cost = gamma < 1.0 ? (1.0 - d) / (1.0 - gamma) : L;
      bound_[h] = static_cast<float>(R.step * cost + d * R.goal);
    }
    return;
  }
  // bound_[1] = R_goal, bound_[n] = R_step + γ bound_[n - 1]: every step of the walk pays the step reward.
  bound_.assign(static_cast<size_t>(mdp.maxSteps()) + 1, 0.f);
  double b = R.goal;
  for (size_t n = 1; n < bound_.size(); ++n)
  {
    bound_[n] = static_cast<float>(b);
    b = R.step + gamma * b;
  }
}

WalkHorizons::WalkHorizons(const NavMdp& mdp, bool shortcuts) : mdp_(&mdp), shortcuts_(shortcuts)
{
  // A move's units: 1 on a tree map; on a graph map its duration rounded up, so a horizon never understates a length.
  cost_.assign(static_cast<size_t>(mdp.numStates()) * static_cast<size_t>(mdp.numActions()), 1);
  if (mdp.metric())
    for (int s = 0; s < mdp.numStates(); ++s)
      for (int a = 0; a < mdp.numActions(); ++a)
        cost_[static_cast<size_t>(s * mdp.numActions() + a)] = static_cast<int32_t>(
            std::ceil(mdp.duration(s, static_cast<Action>(a)) * kMetricHorizonUnits));
}

void WalkHorizons::compute(const std::vector<Transition>& walk)
{
  // Backwards over the episode, for every goal j, the horizon of move t: 1 when its s' is g_j, else 1 + the
  // horizon from s': the walk's own (that of move t + 1) or, with shortcuts, the fewest over every later move out
  // of s' (best_). 0 (kNever) when no later move reached g_j.
  const TopoMap& map = mdp_->map();
  const size_t T = walk.size(), G = map.goals().size();
  constexpr int32_t kNever = 0;
  horizons_.assign(T * G, kNever);
  if (shortcuts_ && best_.empty())
    best_.assign(static_cast<size_t>(mdp_->numStates()) * G, kNever);
  for (size_t t = T; t-- > 0;)
  {
    const Transition& m = walk[t];
    int32_t* h = &horizons_[t * G];
    const int arrived = map.goalIndex(m.next);
    const int32_t cost = cost_[static_cast<size_t>(m.state * mdp_->numActions() + m.action)];
    for (size_t j = 0; j < G; ++j)
    {
      int32_t from_next = kNever;  // steps from s' to g_j through the moves after t
      if (shortcuts_)
        from_next = best_[static_cast<size_t>(m.next) * G + j];
      else if (t + 1 < T)  // move t + 1 leaves s'
        from_next = horizons_[(t + 1) * G + j];
      h[j] = static_cast<int>(j) == arrived ? cost : (from_next == kNever ? kNever : from_next + cost);
    }
    if (shortcuts_)
    {
      int32_t* best = &best_[static_cast<size_t>(m.state) * G];
      for (size_t j = 0; j < G; ++j)
        if (h[j] != kNever && (best[j] == kNever || h[j] < best[j]))
          best[j] = h[j];
    }
  }
  if (shortcuts_)  // only the rows of states the walk left were set
    for (const Transition& m : walk)
      std::fill_n(best_.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(m.state) * G), G, kNever);
}

uint16_t WalkHorizons::of(size_t step, int goal_state) const
{
  const TopoMap& map = mdp_->map();
  const int j = map.goalIndex(goal_state);
  if (j < 0)
    return 0;
  const int h = horizons_[step * map.goals().size() + static_cast<size_t>(j)];
  if (mdp_->metric() && h > 65535)
    return 0;  // rounding a length down would overstate its return
  return static_cast<uint16_t>(std::min(h, 65535));
}
}  // namespace lifelong_nav
