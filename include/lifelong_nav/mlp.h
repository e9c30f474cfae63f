/// @file mlp.h
/// The Q-network of docs/profiles.md: an MLP n → h → h → 4 with ReLU, whose input is one or two one-hot blocks.
/// The input is given as the indices of its ones ("hot indices"), so the first layer is the sum of one or
/// two weight columns plus the bias and its gradient touches those columns only.
/// Parameters live in one flat float buffer (W1, b1, W2, b2, W3, b3; matrices column-major) so an optimiser
/// can treat them as one vector. The implementation is compiled with its own flags (cmake/dqn.cmake); every
/// product is a fixed sequence of fused multiply-adds (src/core/mlp.cpp), so a seeded run does not depend on
/// blocking, alignment or vector width.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "lifelong_nav/aligned_buffer.h"
#include "lifelong_nav/rng.h"

namespace lifelong_nav
{
/// Sizes of the network.
struct MlpShape
{
  int inputs = 0;   ///< n, the input width (|S| + |G| for the goal-conditioned planner)
  int hidden = 0;   ///< h, width of both hidden layers
  int outputs = 4;  ///< m = |A|
};

/// Offsets of each parameter block in the flat buffer.
struct MlpLayout
{
  size_t w1 = 0, b1 = 0, w2 = 0, b2 = 0, w3 = 0, b3 = 0, total = 0;
  explicit MlpLayout(const MlpShape& s);
};

/// Test hook: run the portable kernels even where AVX-512 ones exist. Both compute every entry as the same
/// sequence of fused multiply-adds (the portable loop skips exact zeros), so they agree bit for bit, which the
/// tests check. Not thread-safe; nothing outside the tests needs it.
void setPortableKernelsForTesting(bool on);

class Mlp
{
public:
  /// Throws ArgumentError on non-positive sizes.
  explicit Mlp(const MlpShape& shape);
  Mlp(const Mlp& other);
  Mlp& operator=(const Mlp& other);
  Mlp(Mlp&&) noexcept;
  Mlp& operator=(Mlp&&) noexcept;
  ~Mlp();

  const MlpShape& shape() const
  {
    return shape_;
  }
  const MlpLayout& layout() const
  {
    return layout_;
  }
  size_t numParams() const
  {
    return params_.size();
  }

  /// Glorot-uniform weights, zero biases (the Keras default the paper's implementation would have used).
  void initialize(Rng& rng);

  /// 64-byte aligned storage (aligned_buffer.h).
  FloatBuffer& params()
  {
    return params_;
  }
  const FloatBuffer& params() const
  {
    return params_;
  }
  /// Gradient of the last backward(), same layout as params().
  const FloatBuffer& grads() const
  {
    return grads_;
  }
  /// Columns of W1 that the last backward() wrote (each once, ascending); all other W1 gradient columns are zero.
  const std::vector<int>& touchedInputs() const
  {
    return touched_;
  }

  /// Q-values of one input; hot1 < 0 means a single one-hot block. `q` receives outputs() values.
  void predict(int hot0, int hot1, float* q) const;

  /// Forward a batch and keep the activations for backward(). hot1 may be null (single one-hot input).
  /// `q` receives outputs × batch values, column b holding sample b.
  void forward(const int* hot0, const int* hot1, int batch, float* q);

  /// Backward through the first `batch` samples of the last forward(): dq (outputs × batch, column-major) is
  /// dLoss/dQ. Overwrites grads().
  void backward(const float* dq, int batch);

private:
  struct Workspace;
  MlpShape shape_;
  MlpLayout layout_;
  FloatBuffer params_;
  FloatBuffer grads_;
  std::vector<int> touched_;
  std::vector<int> last_hot0_, last_hot1_;
  bool last_two_hot_ = true;
  std::unique_ptr<Workspace> ws_;
};
}  // namespace lifelong_nav
