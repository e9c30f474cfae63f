/// @file aligned_buffer.h
/// A float vector whose storage is 64-byte aligned. The network keeps its parameters and scratch in these: with
/// malloc's varying alignment, loops that peel a different number of leading elements per alignment (the Eigen
/// reductions of an earlier version) round differently, so two runs with the same seed could differ. Neither the
/// kernels nor the Eigen expressions of the network now depend on alignment (docs/dqn.md, "Determinism"); the
/// alignment is kept for speed and for fixed offsets of every block.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

namespace lifelong_nav
{
template <typename T, size_t Align = 64>
struct AlignedAllocator
{
  using value_type = T;
  template <typename U>
  struct rebind
  {
    using other = AlignedAllocator<U, Align>;
  };
  AlignedAllocator() noexcept = default;
  template <typename U>
  AlignedAllocator(const AlignedAllocator<U, Align>&) noexcept
  {}
  T* allocate(size_t n)
  {
    const size_t bytes = ((n * sizeof(T) + Align - 1) / Align) * Align;
    void* p = std::aligned_alloc(Align, bytes ? bytes : Align);
    if (!p)
      throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t) noexcept
  {
    std::free(p);
  }
  template <typename U>
  bool operator==(const AlignedAllocator<U, Align>&) const noexcept
  {
    return true;
  }
  template <typename U>
  bool operator!=(const AlignedAllocator<U, Align>&) const noexcept
  {
    return false;
  }
};

/// 64-byte aligned float storage.
using FloatBuffer = std::vector<float, AlignedAllocator<float>>;
}  // namespace lifelong_nav
