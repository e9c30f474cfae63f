// The network: forward matches a dense reference, every gradient matches finite differences, the sparse
// first-layer gradient touches exactly the hot columns; each with this build's hand-written kernels and with the
// Eigen twins alone, and every kernel against its twin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/kernels.h"
#include "lifelong_nav/mlp.h"

using namespace lifelong_nav;

namespace
{
// The kernel settings a test runs under: every hand kernel of this build, then none (the Eigen twins alone).
std::vector<unsigned> kernelSettings()
{
  std::vector<unsigned> out{compiledHandKernels()};
  if (out[0] != 0u)
    out.push_back(0u);
  return out;
}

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

// Glorot weights, then non-zero biases (scale · N(0, 1)) so every ReLU region is exercised.
void initializeWithBiases(Mlp& net, Rng& rng, double scale)
{
  net.initialize(rng);
  for (size_t i = net.layout().b1; i < net.layout().w2; ++i)
    net.params()[i] = static_cast<float>(scale * rng.normal());
  for (size_t i = net.layout().b2; i < net.layout().w3; ++i)
    net.params()[i] = static_cast<float>(scale * rng.normal());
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

// Every analytic gradient against central differences. `inputs`, `hidden`, `batch` chosen to cover the kernels'
// edges: partial register tiles in rows and columns.
void gradientCheck(bool two_hot, int inputs = 9, int hidden = 6, int batch = 4)
{
  Mlp net(MlpShape{inputs, hidden, 4});
  Rng rng(3);
  initializeWithBiases(net, rng, 0.3);
  Batch b;
  const int split = inputs * 2 / 3;  // "states" below, "goals" above
  for (int i = 0; i < batch; ++i)
  {
    b.h0.push_back(static_cast<int>(rng.below(static_cast<uint32_t>(split))));
    b.h1.push_back(split + static_cast<int>(rng.below(static_cast<uint32_t>(inputs - split))));
    b.a.push_back(static_cast<int>(rng.below(4)));
    b.y.push_back(2.0 * rng.normal());
  }
  const int B = batch;
  std::vector<float> q(static_cast<size_t>(4 * B)), dq(static_cast<size_t>(4 * B), 0.f);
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

// Forward + backward of a paper-maze-sized network on a random batch; returns Q then every gradient.
std::vector<float> runOnce(const Mlp& init, int batch, int backward_batch, std::vector<float>* single = nullptr)
{
  Mlp net(init);
  Rng rng(9);
  std::vector<int> h0, h1;
  for (int i = 0; i < batch; ++i)
  {
    h0.push_back(static_cast<int>(rng.below(108)));
    h1.push_back(108 + static_cast<int>(rng.below(18)));
  }
  std::vector<float> out(static_cast<size_t>(4 * batch)), dq(static_cast<size_t>(4 * backward_batch), 0.f);
  net.forward(h0.data(), h1.data(), batch, out.data());
  for (int i = 0; i < backward_batch; ++i)
    dq[static_cast<size_t>(4 * i + i % 4)] = 0.01f * static_cast<float>(i + 1) * (i % 3 == 0 ? -1.f : 1.f);
  net.backward(dq.data(), backward_batch);
  out.insert(out.end(), net.grads().begin(), net.grads().end());
  if (single)
    for (int i = 0; i < batch; ++i)
    {
      float q[4];
      net.predict(h0[static_cast<size_t>(i)], h1[static_cast<size_t>(i)], q);
      single->insert(single->end(), q, q + 4);
    }
  return out;
}
}  // namespace

// A test run once per kernel setting.
class MlpBothWays : public ::testing::TestWithParam<unsigned>
{
protected:
  void SetUp() override
  {
    setHandKernels(GetParam());
  }
  void TearDown() override
  {
    setHandKernels(compiledHandKernels());
  }
};
INSTANTIATE_TEST_SUITE_P(Kernels, MlpBothWays, ::testing::ValuesIn(kernelSettings()),
                         [](const ::testing::TestParamInfo<unsigned>& p) { return p.param ? "hand" : "eigen"; });

TEST(Mlp, LayoutCountsEveryParameter)
{
  const MlpShape s{126, 190, 4};
  const MlpLayout L(s);
  EXPECT_EQ(L.total, 126u * 190 + 190 + 190 * 190 + 190 + 4 * 190 + 4);
  Mlp net(s);
  EXPECT_EQ(net.numParams(), L.total);
  EXPECT_THROW(Mlp(MlpShape{0, 5, 4}), ArgumentError);
}

TEST_P(MlpBothWays, PredictAndBatchForwardMatchDenseReference)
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

TEST_P(MlpBothWays, TwoHotGradientsMatchFiniteDifferences)
{
  gradientCheck(true);
}

TEST_P(MlpBothWays, OneHotGradientsMatchFiniteDifferences)
{
  gradientCheck(false);
}

// Backpropagation in double precision, written out plainly, for sizes where finite differences with a float
// network keep crossing ReLU kinks.
std::vector<double> referenceGradients(const Mlp& net, const std::vector<int>& h0, const std::vector<int>& h1,
                                       const std::vector<float>& dq)
{
  const int h = net.shape().hidden, m = net.shape().outputs;
  const MlpLayout& L = net.layout();
  const FloatBuffer& p = net.params();
  auto W = [&](size_t base, int rows, int r, int c) { return static_cast<double>(p[base + static_cast<size_t>(c) * rows + static_cast<size_t>(r)]); };
  std::vector<double> g(net.numParams(), 0.0);
  for (size_t b = 0; b < h0.size(); ++b)
  {
    std::vector<double> a1(static_cast<size_t>(h)), a2(static_cast<size_t>(h)), d2(static_cast<size_t>(h)), d1(static_cast<size_t>(h));
    for (int i = 0; i < h; ++i)
      a1[static_cast<size_t>(i)] = std::max(0.0, W(L.w1, h, i, h0[b]) + (h1[b] >= 0 ? W(L.w1, h, i, h1[b]) : 0.0) + p[L.b1 + static_cast<size_t>(i)]);
    for (int i = 0; i < h; ++i)
    {
      double acc = p[L.b2 + static_cast<size_t>(i)];
      for (int j = 0; j < h; ++j)
        acc += W(L.w2, h, i, j) * a1[static_cast<size_t>(j)];
      a2[static_cast<size_t>(i)] = std::max(0.0, acc);
    }
    for (int a = 0; a < m; ++a)
    {
      const double d = dq[b * static_cast<size_t>(m) + static_cast<size_t>(a)];
      g[L.b3 + static_cast<size_t>(a)] += d;
      for (int j = 0; j < h; ++j)
        g[L.w3 + static_cast<size_t>(j) * m + static_cast<size_t>(a)] += d * a2[static_cast<size_t>(j)];
    }
    for (int j = 0; j < h; ++j)
    {
      double acc = 0.0;
      for (int a = 0; a < m; ++a)
        acc += W(L.w3, m, a, j) * dq[b * static_cast<size_t>(m) + static_cast<size_t>(a)];
      d2[static_cast<size_t>(j)] = a2[static_cast<size_t>(j)] > 0.0 ? acc : 0.0;
      g[L.b2 + static_cast<size_t>(j)] += d2[static_cast<size_t>(j)];
    }
    for (int i = 0; i < h; ++i)
      for (int j = 0; j < h; ++j)
        g[L.w2 + static_cast<size_t>(j) * h + static_cast<size_t>(i)] += d2[static_cast<size_t>(i)] * a1[static_cast<size_t>(j)];
    for (int j = 0; j < h; ++j)
    {
      double acc = 0.0;
      for (int i = 0; i < h; ++i)
        acc += W(L.w2, h, i, j) * d2[static_cast<size_t>(i)];
      d1[static_cast<size_t>(j)] = a1[static_cast<size_t>(j)] > 0.0 ? acc : 0.0;
      g[L.b1 + static_cast<size_t>(j)] += d1[static_cast<size_t>(j)];
      g[L.w1 + static_cast<size_t>(h0[b]) * h + static_cast<size_t>(j)] += d1[static_cast<size_t>(j)];
      if (h1[b] >= 0)
        g[L.w1 + static_cast<size_t>(h1[b]) * h + static_cast<size_t>(j)] += d1[static_cast<size_t>(j)];
    }
  }
  return g;
}

TEST_P(MlpBothWays, GradientsMatchADoublePrecisionReferenceAtOddSizes)
{
  // Sizes that leave partial register tiles in rows and columns of every product.
  struct Case
  {
    MlpShape shape;
    bool two_hot;
  };
  for (const Case& c : {Case{{23, 37, 4}, true}, Case{{126, 190, 4}, true}, Case{{11, 17, 4}, false}})
    for (int batch : {19, 32, 3})
    {
      const MlpShape& shape = c.shape;
      Mlp net(shape);
      Rng rng(static_cast<uint64_t>(shape.hidden * 100 + batch));
      initializeWithBiases(net, rng, 0.3);
      std::vector<int> h0, h1;
      const int split = shape.inputs * 2 / 3;
      for (int i = 0; i < batch; ++i)
      {
        h0.push_back(static_cast<int>(rng.below(static_cast<uint32_t>(split))));
        h1.push_back(c.two_hot ? split + static_cast<int>(rng.below(static_cast<uint32_t>(shape.inputs - split))) : -1);
      }
      const bool two_hot = c.two_hot;
      std::vector<float> q(static_cast<size_t>(4 * batch)), dq(static_cast<size_t>(4 * batch));
      net.forward(h0.data(), two_hot ? h1.data() : nullptr, batch, q.data());
      for (float& d : dq)
        d = static_cast<float>(0.1 * rng.normal());
      net.backward(dq.data(), batch);
      const std::vector<double> ref = referenceGradients(net, h0, h1, dq);
      int bad = 0;
      for (size_t k = 0; k < ref.size(); ++k)
        if (std::fabs(net.grads()[k] - ref[k]) > 1e-5 + 1e-4 * std::fabs(ref[k]) && ++bad <= 5)
          ADD_FAILURE() << "hidden " << shape.hidden << " batch " << batch << " parameter " << k << ": "
                        << net.grads()[k] << " vs " << ref[k];
      EXPECT_EQ(bad, 0) << "hidden " << shape.hidden << " batch " << batch;
    }
}

TEST(Mlp, EachHandKernelAgreesWithItsEigenTwin)
{
  // Each function that has a hand-written kernel in this build runs both ways, every other function on its Eigen
  // twin: Q, every gradient and predict()'s Q must agree to float rounding (the two sum in different orders).
  const unsigned compiled = compiledHandKernels();
  if (compiled == 0)
    GTEST_SKIP() << "this build has no hand-written kernels (" << dqnBuildDescription() << ")";
  Mlp net(MlpShape{126, 190, 4});
  Rng rng(5);
  initializeWithBiases(net, rng, 0.1);
  for (unsigned bit : {kKernelAffine, kKernelPredict, kKernelWeightGrad, kKernelInputGrad})
  {
    if (!(compiled & bit))
      continue;
    for (int batch : {64, 45, 7})
    {
      auto run = [&](unsigned kernels) {
        setHandKernels(kernels);
        std::vector<float> single;
        std::vector<float> all = runOnce(net, batch, std::min(batch, 32), &single);
        all.insert(all.end(), single.begin(), single.end());  // Q, gradients, then predict()'s Q
        setHandKernels(compiledHandKernels());
        return all;
      };
      const std::vector<float> eigen = run(0u), kernel = run(bit);
      ASSERT_EQ(eigen.size(), kernel.size());
      size_t bad = 0, same = 0;
      for (size_t i = 0; i < eigen.size(); ++i)
      {
        same += eigen[i] == kernel[i];
        if (std::fabs(eigen[i] - kernel[i]) > 1e-6f + 1e-5f * std::fabs(eigen[i]) && ++bad <= 3)
          ADD_FAILURE() << handKernelNames(bit) << ", batch " << batch << ", entry " << i << ": Eigen " << eigen[i]
                        << ", kernel " << kernel[i];
      }
      EXPECT_EQ(bad, 0u) << handKernelNames(bit) << ", batch " << batch;
      // The two paths round differently somewhere, else the switch did not switch.
      EXPECT_LT(same, eigen.size()) << handKernelNames(bit) << ", batch " << batch << ": bit-identical";
    }
  }
}

TEST(Mlp, HandKernelsKeepTheirFixedFmaSequence)
{
  // The kernels compute every entry as its initial value followed by fused multiply-adds in ascending k, the
  // rounding of the models in docs/results: with every kernel on, a single-sample predict() (a one-column loop
  // that skips zeros) must equal the batch forward (register tiles) bit for bit.
  if (compiledHandKernels() == 0)
    GTEST_SKIP() << "this build has no hand-written kernels (" << dqnBuildDescription() << ")";
  Mlp net(MlpShape{126, 190, 4});
  Rng rng(5);
  initializeWithBiases(net, rng, 0.1);
  for (int batch : {64, 45, 7})
  {
    std::vector<float> single;
    const std::vector<float> all = runOnce(net, batch, std::min(batch, 32), &single);
    for (size_t i = 0; i < single.size(); ++i)
      EXPECT_EQ(single[i], all[i]) << "batch " << batch << ", Q entry " << i;
  }
}

TEST_P(MlpBothWays, PredictMatchesTheBatchForward)
{
  // With the Eigen twins predict() is a matrix-vector product and the batch forward a matrix product: equal to
  // rounding (bit for bit with the kernels, above).
  Mlp net(MlpShape{126, 190, 4});
  Rng rng(6);
  initializeWithBiases(net, rng, 0.1);
  std::vector<float> single;
  const std::vector<float> all = runOnce(net, 33, 32, &single);
  for (size_t i = 0; i < single.size(); ++i)
    EXPECT_NEAR(single[i], all[i], 1e-6f + 1e-5f * std::fabs(all[i])) << "Q entry " << i;
}

TEST_P(MlpBothWays, FirstLayerGradientTouchesOnlyHotColumns)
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

#if !LN_DQN_KERNELS
TEST(Mlp, KernelsOffCompilesNoHandKernel)
{
  // LN_DQN_KERNELS=OFF (cmake/dqn_build.cmake): the library must carry no hand-written kernel, only Eigen.
  EXPECT_EQ(compiledHandKernels(), 0u) << dqnBuildDescription();
  EXPECT_EQ(handKernelNames(compiledHandKernels()), "none");
}
#endif

TEST_P(MlpBothWays, PredictFromSeveralThreadsAtOnce)
{
  // The planner node serves routes while a training thread reads the same model: concurrent predict() calls on
  // one network must each give the serial answer.
  Mlp net(MlpShape{126, 190, 4});
  Rng rng(8);
  initializeWithBiases(net, rng, 0.1);
  const int n = 3000;
  std::vector<int> h0(n), h1(n);
  for (int i = 0; i < n; ++i)
  {
    h0[static_cast<size_t>(i)] = static_cast<int>(rng.below(108));
    h1[static_cast<size_t>(i)] = 108 + static_cast<int>(rng.below(18));
  }
  std::vector<float> serial(4 * static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    net.predict(h0[static_cast<size_t>(i)], h1[static_cast<size_t>(i)], serial.data() + 4 * i);
  std::vector<std::vector<float>> out(4, std::vector<float>(serial.size()));
  std::vector<std::thread> threads;
  for (size_t t = 0; t < out.size(); ++t)
    threads.emplace_back([&, t]() {
      for (int k = 0; k < n; ++k)
      {
        const int i = static_cast<int>((static_cast<size_t>(k) * 7 + t * 1001) % static_cast<size_t>(n));
        net.predict(h0[static_cast<size_t>(i)], h1[static_cast<size_t>(i)], out[t].data() + 4 * i);
      }
    });
  for (std::thread& th : threads)
    th.join();
  for (size_t t = 0; t < out.size(); ++t)
    EXPECT_EQ(out[t], serial) << "thread " << t;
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
