// Adam, written so that the dense and the lazy step share one element-wise rule.
#include "lifelong_nav/adam.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "lifelong_nav/kernels.h"
#include "nn_kernels.h"

namespace lifelong_nav
{
Adam::Adam(size_t num_params, const AdamConfig& config) : config_(config), m_(num_params, 0.f), v_(num_params, 0.f)
{}

// θ ← θ − α/(1−β1^t) · m / (√v/√(1−β2^t) + ε): the textbook m̂/(√v̂+ε) with the bias corrections folded into
// two scalars, so the update is a plain element-wise sweep. The rule is the same for every element, so a dense
// and a lazy step on the same column agree exactly and a seeded run is reproducible.
//
// Eigen twin: Eigen's square root (with EIGEN_FAST_MATH, Eigen 3.4's default, a hardware estimate refined by a
// Newton step) and an IEEE division, in blocks of kAdamBlock elements so that the three statements of a block
// (m, v, θ) find their operands in L1. The AVX-512 kernel (nn_kernels.h) takes the division from a refined
// estimate too: IEEE square root and division share one divider and were a fifth of a paper-profile update.
void Adam::update(float* params, const float* grads, size_t begin, size_t end, float step_size, float inv_sqrt_c2)
{
  const float b1 = static_cast<float>(config_.beta1), b2 = static_cast<float>(config_.beta2);
  // 1 − β in double: 1.f − 0.999f would be off by 1.3e-5 relative (cancellation).
  const float one_b1 = static_cast<float>(1.0 - config_.beta1), one_b2 = static_cast<float>(1.0 - config_.beta2);
  const float eps = static_cast<float>(config_.epsilon);
#if LN_HAND_KERNELS
  if (handKernels() & kKernelAdam)
    return kernels::adamUpdate(params + begin, grads + begin, m_.data() + begin, v_.data() + begin, end - begin, b1,
                               b2, one_b1, one_b2, eps, step_size, inv_sqrt_c2);
#endif
  constexpr size_t kAdamBlock = 1024;
  for (size_t i = begin; i < end; i += kAdamBlock)
  {
    const Eigen::Index n = static_cast<Eigen::Index>(std::min(kAdamBlock, end - i));
    const Eigen::Map<const Eigen::ArrayXf> g(grads + i, n);
    Eigen::Map<Eigen::ArrayXf> p(params + i, n), m(m_.data() + i, n), v(v_.data() + i, n);
    m = b1 * m + one_b1 * g;
    v = b2 * v + one_b2 * (g * g);
    p -= step_size * m / (v.sqrt() * inv_sqrt_c2 + eps);
  }
}

void Adam::step(float* params, const float* grads)
{
  ++t_;
  beta1_pow_ *= config_.beta1;
  beta2_pow_ *= config_.beta2;
  const float step_size = static_cast<float>(config_.learning_rate / (1.0 - beta1_pow_));
  const float inv_sqrt_c2 = static_cast<float>(1.0 / std::sqrt(1.0 - beta2_pow_));
  update(params, grads, 0, m_.size(), step_size, inv_sqrt_c2);
}

void Adam::stepSparse(float* params, const float* grads, size_t sparse_begin, size_t rows,
                      const std::vector<int>& columns, size_t dense_begin)
{
  ++t_;
  beta1_pow_ *= config_.beta1;
  beta2_pow_ *= config_.beta2;
  const float step_size = static_cast<float>(config_.learning_rate / (1.0 - beta1_pow_));
  const float inv_sqrt_c2 = static_cast<float>(1.0 / std::sqrt(1.0 - beta2_pow_));
  for (int c : columns)
  {
    const size_t b = sparse_begin + static_cast<size_t>(c) * rows;
    update(params, grads, b, b + rows, step_size, inv_sqrt_c2);
  }
  update(params, grads, dense_begin, m_.size(), step_size, inv_sqrt_c2);
}
}  // namespace lifelong_nav
