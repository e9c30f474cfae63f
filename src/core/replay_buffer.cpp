#include "lifelong_nav/replay_buffer.h"

#include "lifelong_nav/exceptions.h"

namespace lifelong_nav
{
static_assert(sizeof(Transition) == 20, "Transition::horizon is meant to fill padding, not to grow the replay");

ReplayBuffer::ReplayBuffer(size_t capacity)
{
  if (capacity == 0)
    throw ArgumentError("ReplayBuffer: capacity must be positive");
  data_.resize(capacity);
}

void ReplayBuffer::add(const Transition& t)
{
  data_[head_] = t;
  head_ = head_ + 1 == data_.size() ? 0 : head_ + 1;
  if (size_ < data_.size())
    ++size_;
}

void ReplayBuffer::sample(Rng& rng, int batch, std::vector<uint32_t>& out) const
{
  out.resize(static_cast<size_t>(batch));
  const uint32_t n = static_cast<uint32_t>(size_);
  for (auto& i : out)
    i = rng.below(n);
}
}  // namespace lifelong_nav
