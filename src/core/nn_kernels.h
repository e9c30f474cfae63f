// Hand-written AVX-512 kernels behind some of the network's and Adam's functions (docs/dqn.md, "Kernels").
// Private to the DQN library. They exist only in a build with LN_DQN_KERNELS on (cmake/dqn_build.cmake) whose
// target has AVX-512; every other build, an ARM one included, compiles nn_kernels_avx512.cpp to nothing and runs
// the Eigen twin of each function (src/core/mlp.cpp, adam.cpp). Each kernel keeps the exact rounding of the
// models published in docs/results, which were trained with it.
#pragma once

#include <cstddef>

#if LN_DQN_KERNELS && defined(__AVX512F__)
#define LN_HAND_KERNELS 1
#else
#define LN_HAND_KERNELS 0
#endif

#if LN_HAND_KERNELS
namespace lifelong_nav
{
namespace kernels
{
/// C[:, n] = init + Σ_k A[:, k] · B(k, n) for n < N: A is M × K column-major (leading dimension lda), B(k, n) is
/// B[k·bk + n·bn] (so either orientation of a column-major matrix), C is M × N column-major (ldc), init an optional
/// column of M values. Entry (r, n) is init[r] (or 0) followed by fma(A[r, k], B(k, n), ·) for k = 0, 1, …, K − 1.
void gemm(const float* A, size_t lda, int M, const float* init, const float* B, size_t bk, size_t bn, int K, int N,
          float* C, size_t ldc);

/// y = init + A·x for one column, as the same FMA sequence as gemm() but skipping exact zeros of x (a no-op in an
/// FMA chain; ReLU leaves about half of a hidden activation zero), so it equals gemm() with N = 1.
void gemvSkipZeros(const float* A, size_t lda, int M, const float* init, const float* x, int K, float* y);

/// Y (cols × rows, column-major) = Xᵀ for the rows × cols column-major X.
void transpose(const float* X, int rows, int cols, float* Y);

/// The Adam sweep of adam.cpp on n elements: m ← β1 m + (1−β1) g, v ← β2 v + (1−β2) g², p ← p − s · m / (√v · c + ε),
/// with √v and the division from the hardware estimates refined by one Newton step each.
void adamUpdate(float* p, const float* g, float* m, float* v, size_t n, float beta1, float beta2, float one_minus_beta1,
                float one_minus_beta2, float eps, float step_size, float inv_sqrt_c2);
}  // namespace kernels
}  // namespace lifelong_nav
#endif
