/// @file kernels.h
/// Which implementation runs the Q-network's products and Adam (docs/dqn.md, "Kernels"). Every one of those
/// functions computes with Eigen. A build with LN_DQN_KERNELS on and an AVX-512 target (cmake/dqn_build.cmake)
/// also carries hand-written kernels for some of them, each kept because it beats its Eigen twin in that build;
/// they run by default. Tests and the bench switch them off to run the Eigen twins in the same build.
#pragma once

#include <string>

namespace lifelong_nav
{
/// One bit per function that can run a hand-written kernel.
enum HandKernel : unsigned
{
  kKernelAffine = 1u,      ///< batch forward of a layer, Y = b·1ᵀ + W·X
  kKernelPredict = 2u,     ///< single-sample forward of a layer, y = b + W·x (Mlp::predict)
  kKernelWeightGrad = 4u,  ///< weight gradient, dW = D·Xᵀ
  kKernelInputGrad = 8u,   ///< gradient of a layer's input, dX = Wᵀ·D
  kKernelAdam = 16u,       ///< the element-wise Adam sweep (Adam::step, Adam::stepSparse)
};

/// The kernels compiled into this build (0: Eigen only — LN_DQN_KERNELS off, or a target without AVX-512).
unsigned compiledHandKernels();

/// Run only the kernels in `mask` (those compiled); 0 runs every function's Eigen twin. By default every compiled
/// kernel runs. Process-wide and not thread-safe: meant for tests and the bench.
void setHandKernels(unsigned mask);

/// The kernels that currently run.
unsigned handKernels();

/// Names of the kernels in `mask`, comma-separated ("affine,predict"); "none" for 0.
std::string handKernelNames(unsigned mask);

/// The SIMD instruction sets Eigen vectorises with in the DQN library ("AVX512 AVX2 FMA", "SSE2", "NEON", …).
std::string eigenSimd();

/// How the DQN library was compiled: its -march ("default" when none was given: the compiler's baseline, x86-64 on
/// x86), the SIMD instruction sets Eigen uses, and the compiled kernels.
std::string dqnBuildDescription();
}  // namespace lifelong_nav
