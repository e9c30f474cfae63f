// Adam against numbers worked out by hand (Kingma & Ba, Algorithm 1, α = 0.001, β = (0.9, 0.999), ε = 1e-7) and a
// double-precision reference, each with this build's hand-written kernel and with its Eigen twin alone; and the two
// against each other.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "lifelong_nav/adam.h"
#include "lifelong_nav/kernels.h"
#include "lifelong_nav/rng.h"

using namespace lifelong_nav;

namespace
{
// Random gradients, a quarter exactly zero (as for untouched first-layer columns), magnitudes 1e-4 .. 1.
void randomGradients(Rng& rng, std::vector<float>& g)
{
  for (float& x : g)
    x = rng.uniform() < 0.25 ? 0.f : static_cast<float>(rng.normal() * std::pow(10.0, -4.0 * rng.uniform()));
}

// The kernel settings a test runs under: every hand kernel of this build, then none (the Eigen twins alone).
std::vector<unsigned> kernelSettings()
{
  std::vector<unsigned> out{compiledHandKernels()};
  if (out[0] != 0u)
    out.push_back(0u);
  return out;
}
}  // namespace

// A test run once per kernel setting.
class AdamBothWays : public ::testing::TestWithParam<unsigned>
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
INSTANTIATE_TEST_SUITE_P(Kernels, AdamBothWays, ::testing::ValuesIn(kernelSettings()),
                         [](const ::testing::TestParamInfo<unsigned>& p) { return p.param ? "hand" : "eigen"; });

TEST_P(AdamBothWays, TwoStepsMatchHandComputedValues)
{
  Adam adam(3, AdamConfig());
  std::vector<float> theta = {1.0f, -2.0f, 0.5f};
  // t = 1: m = 0.1 g, v = 0.001 g², m̂ = g, v̂ = g², θ -= 0.001 · g / (|g| + 1e-7).
  const std::vector<float> g1 = {0.1f, -0.2f, 0.0f};
  adam.step(theta.data(), g1.data());
  EXPECT_NEAR(theta[0], 0.9990000010, 1e-6);
  EXPECT_NEAR(theta[1], -1.9990000005, 1e-6);
  EXPECT_FLOAT_EQ(theta[2], 0.5f);
  EXPECT_NEAR(adam.firstMoment()[0], 0.01, 1e-8);
  EXPECT_NEAR(adam.secondMoment()[1], 4e-5, 4e-11);
  // t = 2: m = (0.039, -0.008, -0.05), v = (9.999e-5, 4.996e-5, 2.5e-4),
  // θ -= 0.001 · (m / 0.19) / (sqrt(v / 0.001999) + 1e-7).
  const std::vector<float> g2 = {0.3f, 0.1f, -0.5f};
  adam.step(theta.data(), g2.data());
  EXPECT_EQ(adam.steps(), 2);
  EXPECT_NEAR(adam.firstMoment()[0], 0.039, 4e-8);
  EXPECT_NEAR(adam.firstMoment()[1], -0.008, 1e-8);
  EXPECT_NEAR(adam.secondMoment()[2], 2.5e-4, 1e-9);
  EXPECT_NEAR(theta[0], 0.9980822203, 2e-6);
  EXPECT_NEAR(theta[1], -1.9987336636, 2e-6);
  EXPECT_NEAR(theta[2], 0.5007441366, 2e-6);
}

TEST_P(AdamBothWays, SparseStepEqualsDenseOnTouchedColumnsAndLeavesOthers)
{
  // Layout: 4 columns of 2 rows (the "W1" block), then 3 dense entries.
  const size_t rows = 2, cols = 4, dense_begin = rows * cols, n = dense_begin + 3;
  std::vector<float> g(n, 0.f);
  for (size_t i = 0; i < n; ++i)
    g[i] = 0.01f * static_cast<float>(i + 1);
  // Columns 1 and 3 carry gradient, 0 and 2 do not.
  for (size_t r = 0; r < rows; ++r)
    g[0 * rows + r] = g[2 * rows + r] = 0.f;
  std::vector<float> dense(n, 1.f), sparse(n, 1.f);
  Adam a(n, AdamConfig()), b(n, AdamConfig());
  a.step(dense.data(), g.data());
  b.stepSparse(sparse.data(), g.data(), 0, rows, {1, 3}, dense_begin);
  // Moments were zero, so the untouched columns are identical either way; the touched ones must match exactly.
  EXPECT_EQ(dense, sparse);
  // Second step: column 1 untouched now. Dense decays its moment and keeps moving it; lazy leaves it alone.
  std::vector<float> g2 = g;
  g2[1 * rows] = g2[1 * rows + 1] = 0.f;
  const float before = sparse[1 * rows];
  a.step(dense.data(), g2.data());
  b.stepSparse(sparse.data(), g2.data(), 0, rows, {3}, dense_begin);
  EXPECT_EQ(sparse[1 * rows], before);
  EXPECT_NE(dense[1 * rows], before);
  EXPECT_EQ(dense[3 * rows], sparse[3 * rows]);
  EXPECT_EQ(dense[n - 1], sparse[n - 1]);
}

TEST_P(AdamBothWays, ManyStepsTrackADoublePrecisionReference)
{
  // Random gradients over 200 steps. The AVX-512 kernel takes the square root and the division from refined
  // hardware estimates, Eigen's twin its fast square root (also a refined estimate) and an IEEE division: this
  // bounds what either costs.
  const size_t n = 1003;  // not a multiple of the vector width
  Rng rng(11);
  std::vector<float> theta(n);
  std::vector<double> ref_theta(n), ref_m(n, 0.0), ref_v(n, 0.0);
  for (size_t i = 0; i < n; ++i)
    ref_theta[i] = theta[i] = static_cast<float>(rng.normal());
  const AdamConfig c;
  Adam adam(n, c);
  std::vector<float> g(n);
  for (int t = 1; t <= 200; ++t)
  {
    randomGradients(rng, g);
    adam.step(theta.data(), g.data());
    for (size_t i = 0; i < n; ++i)
    {
      ref_m[i] = c.beta1 * ref_m[i] + (1 - c.beta1) * g[i];
      ref_v[i] = c.beta2 * ref_v[i] + (1 - c.beta2) * g[i] * static_cast<double>(g[i]);
      const double mh = ref_m[i] / (1 - std::pow(c.beta1, t)), vh = ref_v[i] / (1 - std::pow(c.beta2, t));
      ref_theta[i] -= c.learning_rate * mh / (std::sqrt(vh) + c.epsilon);
    }
  }
  double worst = 0.0;
  for (size_t i = 0; i < n; ++i)
    worst = std::max(worst, std::fabs(theta[i] - ref_theta[i]));
  // Float rounding of θ ≈ 1 over 200 updates gives ≈ 2e-6 here; unrefined 14-bit estimates would add up to
  // 200 · α · 2⁻¹⁴ ≈ 1.2e-5.
  EXPECT_LT(worst, 5e-6) << "worst " << worst;
}

TEST(Adam, HandKernelAgreesWithItsEigenTwin)
{
  // The same dense and lazy steps through the AVX-512 kernel and through Eigen: within float rounding of each
  // other, and not identical (the two estimate √v differently), else the switch did not switch.
  if (!(compiledHandKernels() & kKernelAdam))
    GTEST_SKIP() << "this build has no Adam kernel (" << dqnBuildDescription() << ")";
  const size_t rows = 37, cols = 11, dense_begin = rows * cols, n = dense_begin + 1003;
  auto run = [&](unsigned kernels) {
    setHandKernels(kernels);
    Rng rng(21);
    std::vector<float> theta(n), g(n);
    for (float& x : theta)
      x = static_cast<float>(rng.normal());
    Adam adam(n, AdamConfig());
    for (int t = 0; t < 50; ++t)
    {
      randomGradients(rng, g);
      if (t % 2)
        adam.step(theta.data(), g.data());
      else
        adam.stepSparse(theta.data(), g.data(), 0, rows, {1, 4, 10}, dense_begin);
    }
    setHandKernels(compiledHandKernels());
    return theta;
  };
  const std::vector<float> kernel = run(kKernelAdam), eigen = run(0u);
  size_t same = 0;
  double worst = 0.0;
  for (size_t i = 0; i < n; ++i)
  {
    same += kernel[i] == eigen[i];
    worst = std::max(worst, static_cast<double>(std::fabs(kernel[i] - eigen[i])));
  }
  EXPECT_LT(worst, 2e-6) << "worst " << worst;
  EXPECT_LT(same, n) << "bit-identical: was the kernel run?";
}

#if !LN_DQN_KERNELS
TEST(Adam, KernelsOffCompilesNoHandKernel)
{
  EXPECT_EQ(compiledHandKernels() & kKernelAdam, 0u) << dqnBuildDescription();
}
#endif
