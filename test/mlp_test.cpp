// The network: forward matches a dense reference, every gradient matches finite differences, the sparse
// first-layer gradient touches exactly the hot columns.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/mlp.h"

using namespace lifelong_nav;

namespace
{
// Dense double-precision reference of Q for a two-hot (or one-hot when h1 < 0) input.
std::vector<double> referenceQ(const Mlp& net, int h0, int h1)
{
  const MlpShape& s = net.shape();
  const MlpLayout& L = net.layout();
  const FloatBuffer& p = net.params();
  std::vector<double> x(static_cast<size_t>(s.inputs), 0.0);
  x[static_cast<size_t>(h0)] += 1.0;
  if (h1 >= 0)
    x[static_cast<size_t>(h1)] += 1.0;
  auto layer = [&](const std::vector<double>& in, size_t w, size_t b, int rows, int cols, bool relu) {
    std::vector<double> out(static_cast<size_t>(rows));
    for (int r = 0; r < rows; ++r)
    {
      double acc = p[b + static_cast<size_t>(r)];
      for (int c = 0; c < cols; ++c)
        acc += p[w + static_cast<size_t>(c) * rows + static_cast<size_t>(r)] * in[static_cast<size_t>(c)];
      out[static_cast<size_t>(r)] = relu ? std::max(0.0, acc) : acc;
    }
    return out;
  };
  const auto a1 = layer(x, L.w1, L.b1, s.hidden, s.inputs, true);
  const auto a2 = layer(a1, L.w2, L.b2, s.hidden, s.hidden, true);
  return layer(a2, L.w3, L.b3, s.outputs, s.hidden, false);
}

struct Batch
{
  std::vector<int> h0, h1, a;
  std::vector<double> y;
};

double loss(Mlp& net, const Batch& b, bool two_hot)
{
  const int B = static_cast<int>(b.h0.size());
  std::vector<float> q(static_cast<size_t>(4 * B));
  net.forward(b.h0.data(), two_hot ? b.h1.data() : nullptr, B, q.data());
  double l = 0.0;
  for (int i = 0; i < B; ++i)
  {
    const double e = q[static_cast<size_t>(4 * i + b.a[static_cast<size_t>(i)])] - b.y[static_cast<size_t>(i)];
    l += e * e;
  }
  return l / B;
}

void gradientCheck(bool two_hot)
{
  Mlp net(MlpShape{9, 6, 4});
  Rng rng(3);
  net.initialize(rng);
  // Non-zero biases so every ReLU region is exercised.
  for (size_t i = net.layout().b1; i < net.layout().w2; ++i)
    net.params()[i] = static_cast<float>(0.3 * rng.normal());
  for (size_t i = net.layout().b2; i < net.layout().w3; ++i)
    net.params()[i] = static_cast<float>(0.3 * rng.normal());
  Batch b;
  b.h0 = {0, 2, 2, 4};
  b.h1 = {6, 7, 8, 6};
  b.a = {0, 3, 1, 2};
  b.y = {1.0, -2.0, 0.5, 3.0};
  const int B = 4;
  std::vector<float> q(4 * B), dq(4 * B, 0.f);
  net.forward(b.h0.data(), two_hot ? b.h1.data() : nullptr, B, q.data());
  for (int i = 0; i < B; ++i)
    dq[static_cast<size_t>(4 * i + b.a[static_cast<size_t>(i)])] = static_cast<float>(
        2.0 * (q[static_cast<size_t>(4 * i + b.a[static_cast<size_t>(i)])] - b.y[static_cast<size_t>(i)]) / B);
  net.backward(dq.data(), B);
  const FloatBuffer analytic = net.grads();
  const double eps = 1e-2;
  int checked = 0;
  for (size_t k = 0; k < net.numParams(); ++k)
  {
    const float orig = net.params()[k];
    net.params()[k] = static_cast<float>(orig + eps);
    const double lp = loss(net, b, two_hot);
    net.params()[k] = static_cast<float>(orig - eps);
    const double lm = loss(net, b, two_hot);
    net.params()[k] = orig;
    const double numeric = (lp - lm) / (2 * eps);
    EXPECT_NEAR(analytic[k], numeric, 2e-3 + 1e-2 * std::fabs(numeric)) << "parameter " << k;
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(net.numParams()));
}
}  // namespace

TEST(Mlp, LayoutCountsEveryParameter)
{
  const MlpShape s{126, 190, 4};
  const MlpLayout L(s);
  EXPECT_EQ(L.total, 126u * 190 + 190 + 190 * 190 + 190 + 4 * 190 + 4);
  Mlp net(s);
  EXPECT_EQ(net.numParams(), L.total);
  EXPECT_THROW(Mlp(MlpShape{0, 5, 4}), ArgumentError);
}

TEST(Mlp, PredictAndBatchForwardMatchDenseReference)
{
  Mlp net(MlpShape{23, 48, 4});
  Rng rng(1);
  net.initialize(rng);
  const std::vector<int> h0 = {0, 5, 14}, h1 = {15, 22, 18};
  std::vector<float> q(12);
  net.forward(h0.data(), h1.data(), 3, q.data());
  for (int b = 0; b < 3; ++b)
  {
    const auto ref = referenceQ(net, h0[static_cast<size_t>(b)], h1[static_cast<size_t>(b)]);
    float single[4];
    net.predict(h0[static_cast<size_t>(b)], h1[static_cast<size_t>(b)], single);
    for (int a = 0; a < 4; ++a)
    {
      EXPECT_NEAR(q[static_cast<size_t>(4 * b + a)], ref[static_cast<size_t>(a)], 1e-4);
      EXPECT_NEAR(single[a], ref[static_cast<size_t>(a)], 1e-4);
    }
  }
  float one[4];
  net.predict(3, -1, one);
  const auto ref = referenceQ(net, 3, -1);
  for (int a = 0; a < 4; ++a)
    EXPECT_NEAR(one[a], ref[static_cast<size_t>(a)], 1e-4);
}

TEST(Mlp, TwoHotGradientsMatchFiniteDifferences)
{
  gradientCheck(true);
}

TEST(Mlp, OneHotGradientsMatchFiniteDifferences)
{
  gradientCheck(false);
}

TEST(Mlp, FirstLayerGradientTouchesOnlyHotColumns)
{
  Mlp net(MlpShape{10, 8, 4});
  Rng rng(2);
  net.initialize(rng);
  const MlpLayout& L = net.layout();
  std::vector<float> q(8), dq(8, 0.5f);
  std::vector<int> h0 = {1, 3}, h1 = {7, 7};
  net.forward(h0.data(), h1.data(), 2, q.data());
  net.backward(dq.data(), 2);
  EXPECT_EQ(net.touchedInputs(), (std::vector<int>{1, 3, 7}));
  // A second batch on other columns: the stale columns must read zero again.
  h0 = {0, 2};
  h1 = {8, 9};
  net.forward(h0.data(), h1.data(), 2, q.data());
  net.backward(dq.data(), 2);
  EXPECT_EQ(net.touchedInputs(), (std::vector<int>{0, 2, 8, 9}));
  for (int c : {1, 3, 4, 5, 6, 7})
    for (int r = 0; r < 8; ++r)
      EXPECT_EQ(net.grads()[L.w1 + static_cast<size_t>(c) * 8 + static_cast<size_t>(r)], 0.f) << "column " << c;
}

TEST(Mlp, CopyKeepsWeightsButNotGradients)
{
  Mlp net(MlpShape{6, 5, 4});
  Rng rng(4);
  net.initialize(rng);
  std::vector<float> q(4), dq(4, 1.f);
  int h0 = 0, h1 = 5;
  net.forward(&h0, &h1, 1, q.data());
  net.backward(dq.data(), 1);
  const Mlp copy(net);
  EXPECT_EQ(copy.params(), net.params());
  for (float g : copy.grads())
    EXPECT_EQ(g, 0.f);
}
