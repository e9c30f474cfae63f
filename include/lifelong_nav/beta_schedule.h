/// @file beta_schedule.h
/// The β schedule of β-decay transfer learning (paper eq. 5 with ε replaced by β, docs/transfer.md).
#pragma once

namespace lifelong_nav
{
/// β_k = max(β_min, β₀ · e^k) for episode k = 0, 1, ..., with e = (β_min / β₀)^(1 / N), so that β reaches β_min
/// after N episodes and stays there. β_min defaults to 0.1 · β₀ (the same ratio as ε's 1.0 → 0.1).
class BetaDecaySchedule
{
public:
  /// @param beta0 initial β in [0, 1] (eq. 7)
  /// @param decay_episodes N > 0, episodes over which β decays from β₀ to β_min
  /// @param beta_min final β in [0, β₀]; a negative value means 0.1 · β₀
  /// Throws ArgumentError on values out of range.
  BetaDecaySchedule(double beta0, int decay_episodes, double beta_min = -1.0);

  /// A constant β (the `constant-beta` and `no-beta` variants): value(k) = beta for every k.
  static BetaDecaySchedule constant(double beta);

  /// β used during episode k (0-based).
  double value(int episode) const;

  double initial() const
  {
    return beta0_;
  }
  double minimum() const
  {
    return beta_min_;
  }
  /// The per-episode decay factor e (1 for a constant schedule).
  double factor() const
  {
    return factor_;
  }
  int decayEpisodes() const
  {
    return decay_episodes_;
  }

private:
  BetaDecaySchedule() = default;
  double beta0_ = 0.0;
  double beta_min_ = 0.0;
  double factor_ = 1.0;
  int decay_episodes_ = 0;
};
}  // namespace lifelong_nav
