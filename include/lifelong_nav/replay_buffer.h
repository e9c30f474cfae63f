/// @file replay_buffer.h
/// Experience replay of (s, g, a, s', r, done) with state and goal indices, not dense vectors.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "lifelong_nav/rng.h"

namespace lifelong_nav
{
struct Transition
{
  int32_t state = 0;   ///< s
  int32_t goal = 0;    ///< goal state index (not the goal index)
  int32_t next = 0;    ///< s'
  float reward = 0.f;  ///< r
  uint8_t action = 0;  ///< a
  uint8_t done = 0;    ///< 1 when s' is terminal (goal or U): no bootstrap. Truncation is not done.
  /// Return bound (DqnConfig::return_bound): the episode reached `goal` this many steps after s, counting this
  /// step (with bound_shortcuts: the fewest steps through its later moves); 0 when it did not (or the bound is
  /// off). Fills the struct's padding, so sizeof stays 20.
  uint16_t horizon = 0;
};

/// A fixed-capacity ring buffer; the oldest transition is overwritten when full.
class ReplayBuffer
{
public:
  /// Throws ArgumentError when capacity is 0.
  explicit ReplayBuffer(size_t capacity);

  void add(const Transition& t);
  size_t size() const
  {
    return size_;
  }
  size_t capacity() const
  {
    return data_.size();
  }
  const Transition& operator[](size_t i) const
  {
    return data_[i];
  }
  void clear()
  {
    size_ = 0;
    head_ = 0;
  }
  /// `batch` indices drawn uniformly with replacement (size() > 0).
  void sample(Rng& rng, int batch, std::vector<uint32_t>& out) const;

private:
  std::vector<Transition> data_;
  size_t size_ = 0;
  size_t head_ = 0;
};
}  // namespace lifelong_nav
