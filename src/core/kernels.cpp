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

std::string dqnBuildDescription()
{
  return std::string("-march=") + LN_DQN_MARCH + "; Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." +
         std::to_string(EIGEN_MAJOR_VERSION) + "." + std::to_string(EIGEN_MINOR_VERSION) + " SIMD: " +
         Eigen::SimdInstructionSetsInUse() + "; hand kernels: " + handKernelNames(kCompiled);
}
}  // namespace lifelong_nav
