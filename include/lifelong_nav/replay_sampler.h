/// @file replay_sampler.h
/// The trainer's replay sampler (docs/dqn.md, "The trainer's parts"): what a batch is drawn from. Plain: uniform
/// over the time-ordered buffer. With dead-end samples: K samples of every batch are moves this run has seen lead to
/// U, each with a goal drawn uniformly from G (safe exploration stops making those moves, so without them their
/// transitions leave the buffer and their values drift; docs/dqn.md, "Scale").
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "lifelong_nav/dqn_config.h"
#include "lifelong_nav/mdp.h"
#include "lifelong_nav/replay_buffer.h"
#include "lifelong_nav/rng.h"

namespace lifelong_nav
{
/// The (state, action) pairs this run has remembered to lead to U (moves are deterministic: one sighting is proof).
class DeadEndMemory
{
public:
  explicit DeadEndMemory(const NavMdp& mdp);
  /// Notes `t` when its s′ is U.
  void note(const Transition& t);
  /// numActions() flags: whether each action from `state` is known to lead to U.
  const uint8_t* known(int state) const
  {
    return &seen_[static_cast<size_t>(actions_) * static_cast<size_t>(state)];
  }
  /// Actions per state of the map (the stride of the pairs below).
  int actions() const
  {
    return actions_;
  }
  size_t size() const
  {
    return moves_.size();
  }
  /// The k-th pair in the order first seen, as actions() · state + action.
  uint32_t at(size_t k) const
  {
    return moves_[k];
  }

private:
  int unknown_;
  int actions_;
  std::vector<uint8_t> seen_;     ///< |S| x actions
  std::vector<uint32_t> moves_;  ///< actions · s + a, in the order first seen
};

/// Plain replay: the time-ordered ring buffer, batches drawn uniformly with replacement.
class ReplaySampler
{
public:
  explicit ReplaySampler(size_t capacity) : buffer_(capacity)
  {}
  virtual ~ReplaySampler() = default;
  void add(const Transition& t)
  {
    buffer_.add(t);
  }
  const ReplayBuffer& buffer() const
  {
    return buffer_;
  }
  /// `batch` samples into `out`.
  virtual void sample(Rng& rng, int batch, std::vector<Transition>& out);

protected:
  ReplayBuffer buffer_;
  std::vector<uint32_t> idx_;
};

/// Replay with dead-end samples: the last min(K, batch) samples of a batch come from `dead_ends` (once it holds
/// one), each relabelled for a goal of G other than its state's own (Table 1's goal for the single-goal network).
class DeadEndReplay : public ReplaySampler
{
public:
  DeadEndReplay(size_t capacity, const NavMdp& mdp, const DeadEndMemory& dead_ends, int per_batch, int fixed_goal);
  void sample(Rng& rng, int batch, std::vector<Transition>& out) override;

private:
  const NavMdp* mdp_;
  const DeadEndMemory* dead_ends_;
  int per_batch_, fixed_goal_;
};

/// The sampler `c` asks for (dead_end_samples > 0: DeadEndReplay).
std::unique_ptr<ReplaySampler> makeReplaySampler(const DqnConfig& c, const NavMdp& mdp, const DeadEndMemory& dead_ends);
}  // namespace lifelong_nav
