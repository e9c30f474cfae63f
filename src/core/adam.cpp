// Adam, written so that the dense and the lazy step share one element-wise rule.
#include "lifelong_nav/adam.h"

#include <algorithm>
#include <cmath>

namespace lifelong_nav
{
Adam::Adam(size_t num_params, const AdamConfig& config) : config_(config), m_(num_params, 0.f), v_(num_params, 0.f)
{}

// θ ← θ − α/(1−β1^t) · m / (√v/√(1−β2^t) + ε): the textbook m̂/(√v̂+ε) with the bias corrections folded into
// two scalars, so the loop is a plain vectorisable sweep.
void Adam::update(float* params, const float* grads, size_t begin, size_t end, float step_size, float inv_sqrt_c2)
{
  const float b1 = static_cast<float>(config_.beta1), b2 = static_cast<float>(config_.beta2);
  // 1 − β in double: 1.f − 0.999f would be off by 1.3e-5 relative (cancellation).
  const float one_b1 = static_cast<float>(1.0 - config_.beta1), one_b2 = static_cast<float>(1.0 - config_.beta2);
  const float eps = static_cast<float>(config_.epsilon);
  float* __restrict p = params;
  const float* __restrict g = grads;
  float* __restrict m = m_.data();
  float* __restrict v = v_.data();
  // One fused, vectorised sweep (-fno-math-errno lets sqrt vectorise; no FP contraction), element-wise and in
  // the same order for every element, so a dense step and a lazy step on the same column give the same numbers.
  for (size_t i = begin; i < end; ++i)
  {
    const float gi = g[i];
    const float mi = b1 * m[i] + one_b1 * gi;
    const float vi = b2 * v[i] + one_b2 * (gi * gi);
    m[i] = mi;
    v[i] = vi;
    p[i] -= step_size * mi / (std::sqrt(vi) * inv_sqrt_c2 + eps);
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
