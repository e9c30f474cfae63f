// The process-wide choice between the hand-written kernels and their Eigen twins (kernels.h).
#include "lifelong_nav/kernels.h"

#include <Eigen/Core>

#include "nn_kernels.h"

#ifndef LN_DQN_MARCH
#define LN_DQN_MARCH "default"
#endif

namespace lifelong_nav
{
namespace
{
#if LN_HAND_KERNELS
constexpr unsigned kCompiled = kKernelAffine | kKernelPredict | kKernelWeightGrad | kKernelInputGrad | kKernelAdam;
#else
constexpr unsigned kCompiled = 0u;
#endif
unsigned g_kernels = kCompiled;
}  // namespace

unsigned compiledHandKernels()
{
  return kCompiled;
}

void setHandKernels(unsigned mask)
{
  g_kernels = mask & kCompiled;
}

unsigned handKernels()
{
  return g_kernels;
}

std::string handKernelNames(unsigned mask)
{
  static const struct
  {
    unsigned bit;
    const char* name;
  } names[] = {{kKernelAffine, "affine"},
               {kKernelPredict, "predict"},
               {kKernelWeightGrad, "weight_grad"},
               {kKernelInputGrad, "input_grad"},
               {kKernelAdam, "adam"}};
  std::string out;
  for (const auto& n : names)
    if (mask & n.bit)
      out += (out.empty() ? "" : ",") + std::string(n.name);
  return out.empty() ? "none" : out;
}

std::string eigenSimd()
{
  // Eigen's own SimdInstructionSetsInUse() names neither AVX2 nor FMA for an AVX2 + FMA build.
  std::string s;
  auto add = [&s](const char* name) { s += (s.empty() ? "" : " ") + std::string(name); };
#if defined(EIGEN_VECTORIZE_AVX512)
  add("AVX512");
#endif
#if defined(EIGEN_VECTORIZE_AVX2)
  add("AVX2");
#elif defined(EIGEN_VECTORIZE_AVX)
  add("AVX");
#endif
#if defined(EIGEN_VECTORIZE_FMA)
  add("FMA");
#endif
#if !defined(EIGEN_VECTORIZE_AVX) && defined(EIGEN_VECTORIZE_SSE4_2)
  add("SSE4.2");
#elif !defined(EIGEN_VECTORIZE_AVX) && defined(EIGEN_VECTORIZE_SSE2)
  add("SSE2");
#endif
#if defined(EIGEN_VECTORIZE_NEON)
  add("NEON");
#endif
#if defined(EIGEN_VECTORIZE_SVE)
  add("SVE");
#endif
#if defined(EIGEN_VECTORIZE_ALTIVEC) || defined(EIGEN_VECTORIZE_VSX)
  add("AltiVec/VSX");
#endif
  return s.empty() ? "none (scalar)" : s;
}

std::string dqnBuildDescription()
{
  return std::string("-march=") + LN_DQN_MARCH + "; Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." +
         std::to_string(EIGEN_MAJOR_VERSION) + "." + std::to_string(EIGEN_MINOR_VERSION) + ", SIMD " + eigenSimd() +
         "; hand kernels: " + handKernelNames(kCompiled);
}
}  // namespace lifelong_nav
