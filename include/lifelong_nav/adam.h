/// @file adam.h
/// Adam (Kingma & Ba 2015) over a flat parameter vector, with the bias-corrected update
/// θ ← θ − α · m̂ / (√v̂ + ε). `step` is the plain dense algorithm; `stepSparse` is the lazy variant
/// (moments of untouched W1 columns are left alone, like torch.optim.SparseAdam) used by the `fast` profile.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "lifelong_nav/aligned_buffer.h"

namespace lifelong_nav
{
struct AdamConfig
{
  double learning_rate = 0.001;  ///< α
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-7;  ///< the Keras default
};

class Adam
{
public:
  Adam() = default;
  Adam(size_t num_params, const AdamConfig& config);

  const AdamConfig& config() const
  {
    return config_;
  }
  /// α for the following steps (a learning-rate schedule).
  void setLearningRate(double alpha)
  {
    config_.learning_rate = alpha;
  }
  /// Steps taken so far (t).
  int64_t steps() const
  {
    return t_;
  }

  /// One dense Adam step on every parameter.
  void step(float* params, const float* grads);

  /// One lazy step: the dense rule on [dense_begin, size) and on the listed columns (of `rows` floats each,
  /// starting at `sparse_begin`); the moments and values of every other column in [sparse_begin, dense_begin)
  /// stay as they are.
  void stepSparse(float* params, const float* grads, size_t sparse_begin, size_t rows, const std::vector<int>& columns,
                  size_t dense_begin);

  /// Moments, for the model file and tests.
  const FloatBuffer& firstMoment() const
  {
    return m_;
  }
  const FloatBuffer& secondMoment() const
  {
    return v_;
  }

private:
  void update(float* params, const float* grads, size_t begin, size_t end, float step_size, float eps_hat);
  AdamConfig config_;
  FloatBuffer m_, v_;
  int64_t t_ = 0;
  double beta1_pow_ = 1.0, beta2_pow_ = 1.0;
};
}  // namespace lifelong_nav
