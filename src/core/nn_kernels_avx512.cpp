// The AVX-512 kernels declared in nn_kernels.h, moved unchanged from the network and Adam sources of the
// AVX-512-only trainer: the same instructions in the same order, so a native build trains bit-identical models.
// Why each one is still here (it beats its Eigen twin in the same build by a margin the bench measures) is in
// docs/dqn.md, "Kernels". This file compiles to nothing without LN_DQN_KERNELS or without AVX-512.
#include "nn_kernels.h"

#if LN_HAND_KERNELS
#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace lifelong_nav
{
namespace kernels
{
namespace
{
inline __mmask16 laneMask(int n)
{
  return n >= 16 ? static_cast<__mmask16>(0xFFFF)
                 : n <= 0 ? static_cast<__mmask16>(0) : static_cast<__mmask16>((1u << n) - 1u);
}

// What gemm() knows at compile time about B's strides, so that the address arithmetic folds (the network calls it
// with bk = 1 or bn = 1, and with or without an initial column); the FMAs are the same either way.
enum Unit
{
  kNoUnitStride,
  kUnitBk,  // bk == 1: B is read down its columns
  kUnitBn,  // bn == 1: B is read transposed
};

// One register tile: rows [0, 16·NV) (lanes beyond `mk` masked off) × NC columns, NV·NC accumulators. Each loaded
// vector of A serves NC columns; the operands stay in L1/L2 (A ≤ 190 × 190 floats), so no packing is needed.
template <int NV, int NC, Unit U, bool HasInit>
inline void gemmTile(const float* A, size_t lda, const __mmask16* mk, const float* init, const float* B,
                     size_t bk_runtime, size_t bn_runtime, int K, float* C, size_t ldc)
{
  const size_t bk = U == kUnitBk ? 1 : bk_runtime, bn = U == kUnitBn ? 1 : bn_runtime;
  __m512 acc[NC][NV];
#pragma GCC unroll 4
  for (int v = 0; v < NV; ++v)
  {
    const __m512 s = HasInit ? _mm512_maskz_loadu_ps(mk[v], init + 16 * v) : _mm512_setzero_ps();
#pragma GCC unroll 8
    for (int c = 0; c < NC; ++c)
      acc[c][v] = s;
  }
  const float* a = A;
  const float* b = B;
  for (int k = 0; k < K; ++k, a += lda, b += bk)
  {
    __m512 av[NV];
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v)
      av[v] = _mm512_maskz_loadu_ps(mk[v], a + 16 * v);
#pragma GCC unroll 8
    for (int c = 0; c < NC; ++c)
    {
      const __m512 x = _mm512_set1_ps(b[static_cast<size_t>(c) * bn]);
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v)
        acc[c][v] = _mm512_fmadd_ps(av[v], x, acc[c][v]);
    }
  }
#pragma GCC unroll 8
  for (int c = 0; c < NC; ++c)
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v)
      _mm512_mask_storeu_ps(C + static_cast<size_t>(c) * ldc + 16 * v, mk[v], acc[c][v]);
}

constexpr int kTileCols = 8;

template <int NV, Unit U, bool HasInit>
void gemmRowBlock(const float* A, size_t lda, const __mmask16* mk, const float* init, const float* B, size_t bk,
                  size_t bn, int K, int N, float* C, size_t ldc)
{
  int n = 0;
  for (; n + kTileCols <= N; n += kTileCols)
    gemmTile<NV, kTileCols, U, HasInit>(A, lda, mk, init, B + static_cast<size_t>(n) * bn, bk, bn, K,
                                        C + static_cast<size_t>(n) * ldc, ldc);
  const float* Bn = B + static_cast<size_t>(n) * bn;
  float* Cn = C + static_cast<size_t>(n) * ldc;
  switch (N - n)
  {
    case 7:
      return gemmTile<NV, 7, U, HasInit>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    case 6:
      return gemmTile<NV, 6, U, HasInit>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    case 5:
      return gemmTile<NV, 5, U, HasInit>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    case 4:
      return gemmTile<NV, 4, U, HasInit>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    case 3:
      return gemmTile<NV, 3, U, HasInit>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    case 2:
      return gemmTile<NV, 2, U, HasInit>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    case 1:
      return gemmTile<NV, 1, U, HasInit>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    default:
      return;
  }
}
template <Unit U, bool HasInit>
void gemmRows(const float* A, size_t lda, int M, const float* init, const float* B, size_t bk, size_t bn, int K,
              int N, float* C, size_t ldc)
{
  for (int r0 = 0; r0 < M; r0 += 32)
  {
    const int nr = std::min(32, M - r0);
    const __mmask16 mk[2] = {laneMask(nr), laneMask(nr - 16)};
    const float* ib = HasInit ? init + r0 : nullptr;
    if (nr > 16)
      gemmRowBlock<2, U, HasInit>(A + r0, lda, mk, ib, B, bk, bn, K, N, C + r0, ldc);
    else
      gemmRowBlock<1, U, HasInit>(A + r0, lda, mk, ib, B, bk, bn, K, N, C + r0, ldc);
  }
}
}  // namespace

void gemm(const float* A, size_t lda, int M, const float* init, const float* B, size_t bk, size_t bn, int K, int N,
          float* C, size_t ldc)
{
  if (init)
    return bk == 1 ? gemmRows<kUnitBk, true>(A, lda, M, init, B, bk, bn, K, N, C, ldc)
                   : gemmRows<kNoUnitStride, true>(A, lda, M, init, B, bk, bn, K, N, C, ldc);
  if (bk == 1)
    return gemmRows<kUnitBk, false>(A, lda, M, init, B, bk, bn, K, N, C, ldc);
  if (bn == 1)
    return gemmRows<kUnitBn, false>(A, lda, M, init, B, bk, bn, K, N, C, ldc);
  gemmRows<kNoUnitStride, false>(A, lda, M, init, B, bk, bn, K, N, C, ldc);
}

namespace
{
// 16 × 16 in-register transpose: r[i] holds column i of a block, afterwards r[j] holds its row j.
inline void transpose16(__m512 r[16])
{
  __m512 t[16], u[16];
  for (int i = 0; i < 16; i += 2)
  {
    t[i] = _mm512_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
  }
  for (int i = 0; i < 16; i += 4)
  {
    u[i] = _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(t[i]), _mm512_castps_pd(t[i + 2])));
    u[i + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(t[i]), _mm512_castps_pd(t[i + 2])));
    u[i + 2] = _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(t[i + 1]), _mm512_castps_pd(t[i + 3])));
    u[i + 3] = _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(t[i + 1]), _mm512_castps_pd(t[i + 3])));
  }
  // u[4g + q] holds, in 128-bit block b, rows 4g..4g+3 of column 4b + q; gather the four blocks of each row.
  for (int q = 0; q < 4; ++q)
  {
    const __m512 v0 = _mm512_shuffle_f32x4(u[q], u[4 + q], 0x44), v1 = _mm512_shuffle_f32x4(u[q], u[4 + q], 0xEE);
    const __m512 w0 = _mm512_shuffle_f32x4(u[8 + q], u[12 + q], 0x44),
                 w1 = _mm512_shuffle_f32x4(u[8 + q], u[12 + q], 0xEE);
    r[q] = _mm512_shuffle_f32x4(v0, w0, 0x88);
    r[4 + q] = _mm512_shuffle_f32x4(v0, w0, 0xDD);
    r[8 + q] = _mm512_shuffle_f32x4(v1, w1, 0x88);
    r[12 + q] = _mm512_shuffle_f32x4(v1, w1, 0xDD);
  }
}
}  // namespace

void transpose(const float* X, int rows, int cols, float* Y)
{
  const size_t R = static_cast<size_t>(rows), Cn = static_cast<size_t>(cols);
  __m512 r[16];
  for (int r0 = 0; r0 < rows; r0 += 16)
  {
    const __mmask16 mr = laneMask(rows - r0);
    const int nr = std::min(16, rows - r0);
    for (int c0 = 0; c0 < cols; c0 += 16)
    {
      const int nc = std::min(16, cols - c0);
      for (int i = 0; i < 16; ++i)
        r[i] = i < nc ? _mm512_maskz_loadu_ps(mr, X + static_cast<size_t>(c0 + i) * R + static_cast<size_t>(r0))
                      : _mm512_setzero_ps();
      transpose16(r);
      const __mmask16 mc = laneMask(nc);
      for (int j = 0; j < nr; ++j)
        _mm512_mask_storeu_ps(Y + static_cast<size_t>(r0 + j) * Cn + static_cast<size_t>(c0), mc, r[j]);
    }
  }
}

namespace
{
// y[0, 16·NV) = init + Σ_i A[:, nz[i]] · xv[i], one accumulator per vector of rows, all of them live in registers:
// each FMA chain is its entry's own sequence, so only its latency (4 cycles a step) bounds the loop.
template <int NV>
void gemvRows(const float* A, size_t lda, int rows, const float* init, const int* nz, const float* xv, int nnz,
              float* y)
{
  __mmask16 mk[NV];
  __m512 acc[NV];
#pragma GCC unroll 16
  for (int v = 0; v < NV; ++v)
  {
    mk[v] = laneMask(rows - 16 * v);
    acc[v] = init ? _mm512_maskz_loadu_ps(mk[v], init + 16 * v) : _mm512_setzero_ps();
  }
  for (int i = 0; i < nnz; ++i)
  {
    const float* a = A + static_cast<size_t>(nz[i]) * lda;
    const __m512 x = _mm512_set1_ps(xv[i]);
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v)
      acc[v] = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(mk[v], a + 16 * v), x, acc[v]);
  }
#pragma GCC unroll 16
  for (int v = 0; v < NV; ++v)
    _mm512_mask_storeu_ps(y + 16 * v, mk[v], acc[v]);
}

template <int NV>
void gemvBlock(const float* A, size_t lda, int rows, const float* init, const int* nz, const float* xv, int nnz,
               float* y, int nv)
{
  if constexpr (NV > 1)
    if (nv < NV)
      return gemvBlock<NV - 1>(A, lda, rows, init, nz, xv, nnz, y, nv);
  gemvRows<NV>(A, lda, rows, init, nz, xv, nnz, y);
}
}  // namespace

void gemvSkipZeros(const float* A, size_t lda, int M, const float* init, const float* x, int K, float* y)
{
  // The non-zero entries of x and their indices, ascending, compressed 16 at a time: a branch per entry would be
  // mispredicted about half the time (ReLU output), which made a plain skipping loop slower than Eigen's GEMV.
  constexpr int kStack = 1024;
  int nz_stack[kStack];
  float xv_stack[kStack];
  std::vector<int> nz_heap;
  std::vector<float> xv_heap;
  int* nz = nz_stack;
  float* xv = xv_stack;
  if (K > kStack)
  {
    nz_heap.resize(static_cast<size_t>(K));
    xv_heap.resize(static_cast<size_t>(K));
    nz = nz_heap.data();
    xv = xv_heap.data();
  }
  int nnz = 0;
  const __m512i lane = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  for (int k0 = 0; k0 < K; k0 += 16)
  {
    const __mmask16 in = laneMask(K - k0);
    const __m512 xs = _mm512_maskz_loadu_ps(in, x + k0);
    const __mmask16 keep = _mm512_mask_cmp_ps_mask(in, xs, _mm512_setzero_ps(), _CMP_NEQ_UQ);  // NaN is kept
    _mm512_mask_compressstoreu_epi32(nz + nnz, keep, _mm512_add_epi32(lane, _mm512_set1_epi32(k0)));
    _mm512_mask_compressstoreu_ps(xv + nnz, keep, xs);
    nnz += __builtin_popcount(keep);
  }
  // Rows in blocks of up to 16 vectors (256 rows), every block over the same non-zeros.
  for (int r0 = 0; r0 < M; r0 += 256)
  {
    const int rows = std::min(256, M - r0);
    gemvBlock<16>(A + r0, lda, rows, init ? init + r0 : nullptr, nz, xv, nnz, y + r0, (rows + 15) / 16);
  }
}

void adamUpdate(float* params, const float* grads, float* moment1, float* moment2, size_t n, float b1, float b2,
                float one_b1, float one_b2, float eps, float step_size, float inv_sqrt_c2)
{
  float* __restrict p = params;
  const float* __restrict g = grads;
  float* __restrict m = moment1;
  float* __restrict v = moment2;
  const __m512 vb1 = _mm512_set1_ps(b1), vb2 = _mm512_set1_ps(b2), vo1 = _mm512_set1_ps(one_b1),
               vo2 = _mm512_set1_ps(one_b2), veps = _mm512_set1_ps(eps), vstep = _mm512_set1_ps(step_size),
               vc2 = _mm512_set1_ps(inv_sqrt_c2), half = _mm512_set1_ps(0.5f), one = _mm512_set1_ps(1.f),
               two = _mm512_set1_ps(2.f), zero = _mm512_setzero_ps();
  for (size_t i = 0; i < n; i += 16)
  {
    const size_t left = n - i;
    const __mmask16 k = left >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << left) - 1u);
    const __m512 gi = _mm512_maskz_loadu_ps(k, g + i);
    const __m512 mi = _mm512_fmadd_ps(vb1, _mm512_maskz_loadu_ps(k, m + i), _mm512_mul_ps(vo1, gi));
    const __m512 vi = _mm512_fmadd_ps(vb2, _mm512_maskz_loadu_ps(k, v + i), _mm512_mul_ps(vo2, _mm512_mul_ps(gi, gi)));
    _mm512_mask_storeu_ps(m + i, k, mi);
    _mm512_mask_storeu_ps(v + i, k, vi);
    // √v: y ≈ 1/√v (0 where v is 0), s = v·y refined by s += s·(1 − s·y)/2.
    const __mmask16 pos = _mm512_cmp_ps_mask(vi, zero, _CMP_GT_OQ);
    const __m512 y = _mm512_maskz_rsqrt14_ps(pos, vi);
    const __m512 s0 = _mm512_mul_ps(vi, y);
    const __m512 s = _mm512_fmadd_ps(_mm512_mul_ps(half, s0), _mm512_fnmadd_ps(s0, y, one), s0);
    // 1/(s·c + ε): z ≈ 1/d refined by z·(2 − d·z).
    const __m512 d = _mm512_fmadd_ps(s, vc2, veps);
    const __m512 z0 = _mm512_rcp14_ps(d);
    const __m512 z = _mm512_mul_ps(z0, _mm512_fnmadd_ps(d, z0, two));
    const __m512 pi = _mm512_fnmadd_ps(vstep, _mm512_mul_ps(mi, z), _mm512_maskz_loadu_ps(k, p + i));
    _mm512_mask_storeu_ps(p + i, k, pi);
  }
}
}  // namespace kernels
}  // namespace lifelong_nav
#endif
