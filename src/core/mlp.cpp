// Q-network forward/backward in Eigen. Parameters stay in one flat aligned buffer (the model file's layout); each
// block is an Eigen::Map over it, activations and gradients are Maps over the workspace. The first layer never
// sees a dense input: it gathers one or two columns of W1 per sample, and its gradient scatters into the same
// columns. The products go through four functions (affine, predictAffine, weightGrad, inputGrad); each is an
// Eigen expression, and in a build with hand-written kernels (nn_kernels.h) the kernel runs instead unless
// setHandKernels() switched it off. Everything else (gather, ReLU, masks, bias sums, scatter) is element-wise Eigen,
// written so that it rounds exactly like the loops of the kernel-only version it replaced: sums run in ascending
// column order, a NaN stays a NaN through the ReLU.
#include "lifelong_nav/mlp.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/kernels.h"
#include "nn_kernels.h"

namespace lifelong_nav
{
namespace
{
using MatrixMap = Eigen::Map<Eigen::MatrixXf>;
using ConstMatrixMap = Eigen::Map<const Eigen::MatrixXf>;
using VectorMap = Eigen::Map<Eigen::VectorXf>;
using ConstVectorMap = Eigen::Map<const Eigen::VectorXf>;

#if LN_HAND_KERNELS
inline bool kernel(HandKernel k)
{
  return (handKernels() & k) != 0;
}
inline size_t ld(Eigen::Index n)
{
  return static_cast<size_t>(n);
}
#endif

// The blocks of a flat parameter (or gradient) buffer as Eigen maps (layout in mlp.h).
template <typename MatrixT, typename VectorT, typename Float>
struct BlockMaps
{
  MatrixT w1, w2, w3;
  VectorT b1, b2, b3;
  BlockMaps(Float* p, const MlpShape& s, const MlpLayout& L)
    : w1(p + L.w1, s.hidden, s.inputs),
      w2(p + L.w2, s.hidden, s.hidden),
      w3(p + L.w3, s.outputs, s.hidden),
      b1(p + L.b1, s.hidden),
      b2(p + L.b2, s.hidden),
      b3(p + L.b3, s.outputs)
  {
  }
};
using ParamMaps = BlockMaps<ConstMatrixMap, ConstVectorMap, const float>;
using GradMaps = BlockMaps<MatrixMap, VectorMap, float>;

// Y = b·1ᵀ + W·X, the batch forward of a layer.
void affine(MatrixMap Y, const ConstMatrixMap& W, const ConstVectorMap& b, const ConstMatrixMap& X)
{
#if LN_HAND_KERNELS
  if (kernel(kKernelAffine))
    return kernels::gemm(W.data(), ld(W.rows()), static_cast<int>(W.rows()), b.data(), X.data(), 1, ld(X.rows()),
                         static_cast<int>(W.cols()), static_cast<int>(X.cols()), Y.data(), ld(Y.rows()));
#endif
  for (Eigen::Index c = 0; c < Y.cols(); ++c)
    Y.col(c) = b;
  Y.noalias() += W * X;
}

// y = b + W·x for one sample (predict).
void predictAffine(VectorMap y, const ConstMatrixMap& W, const ConstVectorMap& b, const ConstVectorMap& x)
{
#if LN_HAND_KERNELS
  if (kernel(kKernelPredict))
    return kernels::gemvSkipZeros(W.data(), ld(W.rows()), static_cast<int>(W.rows()), b.data(), x.data(),
                                  static_cast<int>(W.cols()), y.data());
#endif
  y = b;
  y.noalias() += W * x;
}

// G = D·Xᵀ, the gradient of a layer's weights from the gradient D of its output and its input X.
void weightGrad(MatrixMap G, const ConstMatrixMap& D, const ConstMatrixMap& X)
{
#if LN_HAND_KERNELS
  if (kernel(kKernelWeightGrad))
    return kernels::gemm(D.data(), ld(D.rows()), static_cast<int>(D.rows()), nullptr, X.data(), ld(X.rows()), 1,
                         static_cast<int>(D.cols()), static_cast<int>(X.rows()), G.data(), ld(G.rows()));
#endif
  G.noalias() = D * X.transpose();
}

// DX = Wᵀ·D, the gradient of a layer's input. `scratch` holds the kernel's transposed operands.
void inputGrad(MatrixMap DX, const ConstMatrixMap& W, const ConstMatrixMap& D, FloatBuffer& scratch)
{
#if LN_HAND_KERNELS
  if (kernel(kKernelInputGrad))
  {
    // The kernel reads its left operand by columns, so it needs Wᵀ as a matrix, or computes DXᵀ = Dᵀ·W from Dᵀ
    // and transposes the result; it copies whichever is less (Wᵀ for the 4-row W3, Dᵀ and DXᵀ for W2). Either way
    // every entry is the same FMA sequence (fma(a, b, c) = fma(b, a, c)).
    const int rows = static_cast<int>(D.rows()), cols = static_cast<int>(D.cols()), n = static_cast<int>(W.cols());
    if (W.size() <= D.size() + DX.size())
    {
      scratch.resize(ld(W.size()));
      kernels::transpose(W.data(), rows, n, scratch.data());
      return kernels::gemm(scratch.data(), ld(n), n, nullptr, D.data(), 1, ld(rows), rows, cols, DX.data(), ld(n));
    }
    scratch.resize(ld(D.size()) + ld(DX.size()));
    float* dt = scratch.data();
    float* dxt = dt + D.size();
    kernels::transpose(D.data(), rows, cols, dt);
    kernels::gemm(dt, ld(cols), cols, nullptr, W.data(), 1, ld(W.rows()), rows, n, dxt, ld(cols));
    return kernels::transpose(dxt, cols, n, DX.data());
  }
#else
  (void)scratch;
#endif
  DX.noalias() = W.transpose() * D;
}

// ReLU; a NaN stays a NaN (so does -0).
template <typename X>
inline void relu(X&& x)
{
  x = (x.array() < 0.f).select(0.f, x.array()).matrix();
}

// out = Σ_c X[:, c] in ascending c (a bias gradient).
inline void sumColumns(VectorMap out, const ConstMatrixMap& X)
{
  out.setZero();
  for (Eigen::Index c = 0; c < X.cols(); ++c)
    out += X.col(c);
}

// x = 0 wherever the activation a is not positive (the ReLU's derivative).
inline void maskInactive(MatrixMap x, const ConstMatrixMap& a)
{
  x = (a.array() > 0.f).select(x.array(), 0.f).matrix();
}

// First layer of one sample before its ReLU: out = (W1[:, hot0] + W1[:, hot1]) + b1, hot1 < 0 for a single
// one-hot block. (The ReLU runs once over the whole batch: one pass over contiguous memory, not one per column.)
template <typename Out>
inline void firstLayer(const ParamMaps& net, int hot0, int hot1, Out&& out)
{
  if (hot1 >= 0)
    out = (net.w1.col(hot0) + net.w1.col(hot1)) + net.b1;
  else
    out = net.w1.col(hot0) + net.b1;
}
}  // namespace

MlpLayout::MlpLayout(const MlpShape& s)
{
  const size_t n = static_cast<size_t>(s.inputs), h = static_cast<size_t>(s.hidden), m = static_cast<size_t>(s.outputs);
  w1 = 0;
  b1 = w1 + h * n;
  w2 = b1 + h;
  b2 = w2 + h * h;
  w3 = b2 + h;
  b3 = w3 + m * h;
  total = b3 + m;
}

// Activations of the last batch forward (post-ReLU; ReLU masks are recovered from them) and backward's scratch.
// Plain buffers that only grow, mapped as Eigen matrices of the current batch: no allocation per update.
struct Mlp::Workspace
{
  FloatBuffer h1, h2;  // hidden × batch, column-major
  FloatBuffer d2, d1;  // dL/d(pre-activation) of the second and first hidden layer, hidden × batch
  FloatBuffer scratch;
  int batch = 0;
};

Mlp::Mlp(const MlpShape& shape) : shape_(shape), layout_(shape), ws_(new Workspace)
{
  if (shape.inputs <= 0 || shape.hidden <= 0 || shape.outputs <= 0)
    throw ArgumentError("Mlp: sizes must be positive (inputs " + std::to_string(shape.inputs) + ", hidden " +
                        std::to_string(shape.hidden) + ", outputs " + std::to_string(shape.outputs) + ")");
  params_.assign(layout_.total, 0.f);
  grads_.assign(layout_.total, 0.f);
}

Mlp::Mlp(const Mlp& o)
  : shape_(o.shape_), layout_(o.layout_), params_(o.params_), grads_(o.layout_.total, 0.f), ws_(new Workspace)
{
}

Mlp& Mlp::operator=(const Mlp& o)
{
  if (this != &o)
  {
    shape_ = o.shape_;
    layout_ = o.layout_;
    params_ = o.params_;
    grads_.assign(layout_.total, 0.f);
    touched_.clear();
    ws_.reset(new Workspace);
  }
  return *this;
}

Mlp::Mlp(Mlp&&) noexcept = default;
Mlp& Mlp::operator=(Mlp&&) noexcept = default;
Mlp::~Mlp() = default;

void Mlp::initialize(Rng& rng)
{
  std::fill(params_.begin(), params_.end(), 0.f);
  auto glorot = [&](size_t offset, int fan_out, int fan_in) {
    const double limit = std::sqrt(6.0 / (fan_in + fan_out));
    const size_t count = static_cast<size_t>(fan_out) * static_cast<size_t>(fan_in);
    for (size_t i = 0; i < count; ++i)
      params_[offset + i] = static_cast<float>((2.0 * rng.uniform() - 1.0) * limit);
  };
  glorot(layout_.w1, shape_.hidden, shape_.inputs);
  glorot(layout_.w2, shape_.hidden, shape_.hidden);
  glorot(layout_.w3, shape_.outputs, shape_.hidden);
}

void Mlp::predict(int hot0, int hot1, float* q) const
{
  // Scratch on the stack, not in the workspace, so that threads may share one network for inference (the planner
  // node serves routes while a training thread reads the same model).
  const int h = shape_.hidden;
  constexpr int kStackHidden = 512;
  float stack[2 * kStackHidden];
  std::vector<float> heap;
  float* scratch = stack;
  if (h > kStackHidden)
  {
    heap.resize(2 * static_cast<size_t>(h));
    scratch = heap.data();
  }
  const ParamMaps net(params_.data(), shape_, layout_);
  VectorMap a1(scratch, h), a2(scratch + h, h);
  firstLayer(net, hot0, hot1, a1);
  relu(a1);
  predictAffine(a2, net.w2, net.b2, ConstVectorMap(a1.data(), h));
  relu(a2);
  predictAffine(VectorMap(q, shape_.outputs), net.w3, net.b3, ConstVectorMap(a2.data(), h));
}

void Mlp::forward(const int* hot0, const int* hot1, int batch, float* q)
{
  const int h = shape_.hidden;
  const size_t hb = static_cast<size_t>(h) * static_cast<size_t>(batch);
  const ParamMaps net(params_.data(), shape_, layout_);
  Workspace& ws = *ws_;
  ws.batch = batch;
  ws.h1.resize(hb);
  ws.h2.resize(hb);
  last_hot0_.assign(hot0, hot0 + batch);
  last_two_hot_ = hot1 != nullptr;
  if (hot1)
    last_hot1_.assign(hot1, hot1 + batch);
  MatrixMap h1(ws.h1.data(), h, batch), h2(ws.h2.data(), h, batch);
  for (int b = 0; b < batch; ++b)
    firstLayer(net, hot0[b], hot1 ? hot1[b] : -1, h1.col(b));
  relu(h1);
  affine(h2, net.w2, net.b2, ConstMatrixMap(h1.data(), h, batch));
  relu(h2);
  affine(MatrixMap(q, shape_.outputs, batch), net.w3, net.b3, ConstMatrixMap(h2.data(), h, batch));
}

void Mlp::backward(const float* dq_data, int batch)
{
  const int h = shape_.hidden, m = shape_.outputs;
  Workspace& ws = *ws_;
  if (batch > ws.batch)
    throw ArgumentError("Mlp::backward: batch " + std::to_string(batch) + " exceeds the last forward's " +
                        std::to_string(ws.batch));
  const ParamMaps net(params_.data(), shape_, layout_);
  GradMaps grad(grads_.data(), shape_, layout_);
  const size_t hb = static_cast<size_t>(h) * static_cast<size_t>(batch);
  const ConstMatrixMap h1(ws.h1.data(), h, batch), h2(ws.h2.data(), h, batch), dq(dq_data, m, batch);
  ws.d2.resize(hb);
  ws.d1.resize(hb);
  MatrixMap d2(ws.d2.data(), h, batch), d1(ws.d1.data(), h, batch);

  // Output layer: dW3 = dq · h2ᵀ, db3 = Σ_b dq.
  weightGrad(grad.w3, dq, h2);
  sumColumns(grad.b3, dq);

  // d2 = W3ᵀ dq, masked by h2 > 0; dW2 = d2 · h1ᵀ.
  inputGrad(d2, net.w3, dq, ws.scratch);
  maskInactive(d2, h2);
  const ConstMatrixMap d2c(d2.data(), h, batch);
  sumColumns(grad.b2, d2c);
  weightGrad(grad.w2, d2c, h1);

  // d1 = W2ᵀ d2, masked by h1 > 0.
  inputGrad(d1, net.w2, d2c, ws.scratch);
  maskInactive(d1, h1);
  sumColumns(grad.b1, ConstMatrixMap(d1.data(), h, batch));

  // W1: only the hot columns of this batch carry gradient. Clear the columns the previous call wrote, then
  // scatter; the touched list lets a lazy optimiser visit just these columns.
  for (int c : touched_)
    grad.w1.col(c).setZero();
  touched_.clear();
  for (int b = 0; b < batch; ++b)
  {
    grad.w1.col(last_hot0_[static_cast<size_t>(b)]) += d1.col(b);
    touched_.push_back(last_hot0_[static_cast<size_t>(b)]);
    if (last_two_hot_)
    {
      grad.w1.col(last_hot1_[static_cast<size_t>(b)]) += d1.col(b);
      touched_.push_back(last_hot1_[static_cast<size_t>(b)]);
    }
  }
  std::sort(touched_.begin(), touched_.end());
  touched_.erase(std::unique(touched_.begin(), touched_.end()), touched_.end());
}
}  // namespace lifelong_nav
