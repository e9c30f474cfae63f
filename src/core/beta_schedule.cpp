#include "lifelong_nav/beta_schedule.h"

#include <cmath>
#include <string>

#include "lifelong_nav/exceptions.h"

namespace lifelong_nav
{
BetaDecaySchedule::BetaDecaySchedule(double beta0, int decay_episodes, double beta_min)
{
  if (!(beta0 >= 0.0 && beta0 <= 1.0))
    throw ArgumentError("beta0 must be in [0, 1], got " + std::to_string(beta0));
  if (decay_episodes <= 0)
    throw ArgumentError("beta decay episodes must be > 0, got " + std::to_string(decay_episodes));
  if (beta_min < 0.0)
    beta_min = 0.1 * beta0;
  if (!(beta_min <= beta0))
    throw ArgumentError("beta_min must be in [0, beta0 = " + std::to_string(beta0) + "], got " +
                        std::to_string(beta_min));
  beta0_ = beta0;
  beta_min_ = beta_min;
  decay_episodes_ = decay_episodes;
  // β₀ = 0 (nothing shared) or β_min = β₀ (no decay requested): a flat schedule.
  factor_ = (beta0 > 0.0 && beta_min > 0.0) ? std::pow(beta_min / beta0, 1.0 / decay_episodes) : 1.0;
  if (beta0 > 0.0 && beta_min == 0.0)
    factor_ = 0.0;  // (0 / β₀)^(1/N): β drops to 0 after the first episode
}

BetaDecaySchedule BetaDecaySchedule::constant(double beta)
{
  if (!(beta >= 0.0 && beta <= 1.0))
    throw ArgumentError("beta must be in [0, 1], got " + std::to_string(beta));
  BetaDecaySchedule s;
  s.beta0_ = beta;
  s.beta_min_ = beta;
  s.factor_ = 1.0;
  s.decay_episodes_ = 0;
  return s;
}

double BetaDecaySchedule::value(int episode) const
{
  if (episode <= 0 || factor_ == 1.0)
    return beta0_;
  // pow rather than repeated multiplication: the same β for episode k whatever the path to it.
  const double b = beta0_ * std::pow(factor_, episode);
  return b > beta_min_ ? b : beta_min_;
}
}  // namespace lifelong_nav
