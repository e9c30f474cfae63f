/// @file mlp.h
/// The Q-network of docs/profiles.md: an MLP n → h → h → 4 with ReLU, whose input is one or two one-hot blocks.
/// The input is given as the indices of its ones ("hot indices"), so the first layer is the sum of one or
/// two weight columns plus the bias and its gradient touches those columns only.
/// Parameters live in one flat float buffer (W1, b1, W2, b2, W3, b3; matrices column-major) so an optimiser
/// can treat them as one vector; the implementation maps each block as an Eigen matrix and computes with Eigen,
/// or with a hand-written kernel where the build has one (kernels.h, docs/dqn.md). It is compiled with its own
/// flags (cmake/dqn_build.cmake): a seeded run is a function of the build.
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

  /// Q-values of one input; hot1 < 0 means a single one-hot block. `q` receives outputs() values. Safe to call
  /// from several threads at once on one network (it writes nothing but `q`).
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
