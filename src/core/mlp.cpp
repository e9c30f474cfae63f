// Q-network forward/backward with Eigen. The first layer never sees a dense input: it gathers one or two
// columns of W1 per sample, and its gradient scatters into the same columns.
#include "lifelong_nav/mlp.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

#include "lifelong_nav/exceptions.h"

namespace lifelong_nav
{
namespace
{
using MatF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;
using VecF = Eigen::Matrix<float, Eigen::Dynamic, 1>;
using MapM = Eigen::Map<MatF>;
using CMapM = Eigen::Map<const MatF>;
using MapV = Eigen::Map<VecF>;
using CMapV = Eigen::Map<const VecF>;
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

// Activations of the last batch forward (post-ReLU; ReLU masks are recovered from them).
struct Mlp::Workspace
{
  MatF h1, h2;
  MatF d1, d2;
  mutable VecF p1, p2, p3;  // single-sample predict()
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
{}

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
  const int n = shape_.inputs, h = shape_.hidden, m = shape_.outputs;
  const float* p = params_.data();
  CMapM w1(p + layout_.w1, h, n), w2(p + layout_.w2, h, h), w3(p + layout_.w3, m, h);
  CMapV b1(p + layout_.b1, h), b2(p + layout_.b2, h), b3(p + layout_.b3, m);
  VecF& a1 = ws_->p1;
  VecF& a2 = ws_->p2;
  if (hot1 >= 0)
    a1 = (w1.col(hot0) + w1.col(hot1) + b1).cwiseMax(0.f);
  else
    a1 = (w1.col(hot0) + b1).cwiseMax(0.f);
  // Column sweeps instead of Eigen's GEMV: its result depends on the alignment of the (malloc'ed) weights, so
  // the same seed could act differently from run to run. Element-wise sweeps round the same at any alignment.
  a2 = b2;
  for (int j = 0; j < h; ++j)
    if (a1[j] != 0.f)
      a2 += a1[j] * w2.col(j);
  a2 = a2.cwiseMax(0.f);
  VecF& out = ws_->p3;
  out = b3;
  for (int j = 0; j < h; ++j)
    if (a2[j] != 0.f)
      out += a2[j] * w3.col(j);
  for (int i = 0; i < m; ++i)
    q[i] = out[i];
}

void Mlp::forward(const int* hot0, const int* hot1, int batch, float* q)
{
  const int n = shape_.inputs, h = shape_.hidden, m = shape_.outputs;
  const float* p = params_.data();
  CMapM w1(p + layout_.w1, h, n), w2(p + layout_.w2, h, h), w3(p + layout_.w3, m, h);
  CMapV b1(p + layout_.b1, h), b2(p + layout_.b2, h), b3(p + layout_.b3, m);
  Workspace& ws = *ws_;
  ws.h1.resize(h, batch);
  ws.h2.resize(h, batch);
  last_hot0_.assign(hot0, hot0 + batch);
  last_two_hot_ = hot1 != nullptr;
  if (hot1)
    last_hot1_.assign(hot1, hot1 + batch);
  for (int b = 0; b < batch; ++b)
  {
    if (hot1)
      ws.h1.col(b) = (w1.col(hot0[b]) + w1.col(hot1[b]) + b1).cwiseMax(0.f);
    else
      ws.h1.col(b) = (w1.col(hot0[b]) + b1).cwiseMax(0.f);
  }
  ws.h2.noalias() = w2 * ws.h1;
  ws.h2 = (ws.h2.colwise() + b2).cwiseMax(0.f);
  MapM out(q, m, batch);
  out.noalias() = w3 * ws.h2;
  out.colwise() += b3;
}

void Mlp::backward(const float* dq_ptr, int batch)
{
  const int n = shape_.inputs, h = shape_.hidden, m = shape_.outputs;
  const float* p = params_.data();
  float* g = grads_.data();
  CMapM w2(p + layout_.w2, h, h), w3(p + layout_.w3, m, h);
  MapM gw1(g + layout_.w1, h, n), gw2(g + layout_.w2, h, h), gw3(g + layout_.w3, m, h);
  MapV gb1(g + layout_.b1, h), gb2(g + layout_.b2, h), gb3(g + layout_.b3, m);
  Workspace& ws = *ws_;
  CMapM dq(dq_ptr, m, batch);
  const auto h1 = ws.h1.leftCols(batch);
  const auto h2 = ws.h2.leftCols(batch);

  gw3.noalias() = dq * h2.transpose();
  gb3 = dq.rowwise().sum();
  ws.d2.noalias() = w3.transpose() * dq;
  ws.d2 = (h2.array() > 0.f).select(ws.d2, 0.f);
  gw2.noalias() = ws.d2 * h1.transpose();
  gb2 = ws.d2.rowwise().sum();
  ws.d1.noalias() = w2.transpose() * ws.d2;
  ws.d1 = (h1.array() > 0.f).select(ws.d1, 0.f);
  gb1 = ws.d1.rowwise().sum();

  // W1: only the hot columns of this batch carry gradient. Clear the columns the previous call wrote, then
  // scatter; the touched list lets a lazy optimiser visit just these columns.
  for (int c : touched_)
    gw1.col(c).setZero();
  touched_.clear();
  for (int b = 0; b < batch; ++b)
  {
    gw1.col(last_hot0_[b]) += ws.d1.col(b);
    touched_.push_back(last_hot0_[b]);
    if (last_two_hot_)
    {
      gw1.col(last_hot1_[b]) += ws.d1.col(b);
      touched_.push_back(last_hot1_[b]);
    }
  }
  std::sort(touched_.begin(), touched_.end());
  touched_.erase(std::unique(touched_.begin(), touched_.end()), touched_.end());
}
}  // namespace lifelong_nav
