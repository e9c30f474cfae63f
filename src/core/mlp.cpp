// Q-network forward/backward. The first layer never sees a dense input: it gathers one or two columns of W1 per
// sample, and its gradient scatters into the same columns. Every other product goes through one kernel, gemm(),
// in which each output entry is its initial value followed by fused multiply-adds in ascending k. That fixed
// sequence makes the result independent of blocking and vector width: the AVX-512 kernel, the portable loop
// (which skips exact zeros, a no-op for an FMA chain), a batch forward and a single-sample predict() all produce
// the same numbers.
#include "lifelong_nav/mlp.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "lifelong_nav/exceptions.h"

#if defined(__AVX512F__)
#include <immintrin.h>
#define LN_MLP_AVX512 1
#endif

namespace lifelong_nav
{
namespace
{
bool g_portable_kernels = false;  // setPortableKernelsForTesting()

// a·b + c, fused where the CPU has FMA (every AVX-512 CPU does), else multiply then add.
inline float madd(float a, float b, float c)
{
#if defined(FP_FAST_FMAF) || defined(__FMA__)
  return std::fma(a, b, c);
#else
  return a * b + c;
#endif
}

// Portable gemm (see gemm() below): one column at a time, the M rows of each k step vectorised by the compiler.
void gemmPortable(const float* A, size_t lda, int M, const float* init, const float* B, size_t bk, size_t bn, int K,
                  int N, float* C, size_t ldc)
{
  for (int n = 0; n < N; ++n)
  {
    float* __restrict y = C + static_cast<size_t>(n) * ldc;
    for (int r = 0; r < M; ++r)
      y[r] = init ? init[r] : 0.f;
    const float* b = B + static_cast<size_t>(n) * bn;
    for (int k = 0; k < K; ++k)
    {
      const float x = b[static_cast<size_t>(k) * bk];
      if (x == 0.f)
        continue;  // fma(a, 0, y) == y: skipping changes nothing (ReLU leaves about half of the inputs zero)
      const float* __restrict a = A + static_cast<size_t>(k) * lda;
      for (int r = 0; r < M; ++r)
        y[r] = madd(a[r], x, y[r]);
    }
  }
}

#if LN_MLP_AVX512
inline __mmask16 laneMask(int n)
{
  return n >= 16 ? static_cast<__mmask16>(0xFFFF)
                 : n <= 0 ? static_cast<__mmask16>(0) : static_cast<__mmask16>((1u << n) - 1u);
}

// One register tile: rows [0, 16·NV) (lanes beyond `mk` masked off) × NC columns, NV·NC accumulators. Each loaded
// vector of A serves NC columns; the operands stay in L1/L2 (A ≤ 190 × 190 floats), so no packing is needed.
template <int NV, int NC>
inline void gemmTile(const float* A, size_t lda, const __mmask16* mk, const float* init, const float* B, size_t bk,
                     size_t bn, int K, float* C, size_t ldc)
{
  __m512 acc[NC][NV];
#pragma GCC unroll 4
  for (int v = 0; v < NV; ++v)
  {
    const __m512 s = init ? _mm512_maskz_loadu_ps(mk[v], init + 16 * v) : _mm512_setzero_ps();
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

template <int NV>
void gemmRowBlock(const float* A, size_t lda, const __mmask16* mk, const float* init, const float* B, size_t bk,
                  size_t bn, int K, int N, float* C, size_t ldc)
{
  int n = 0;
  for (; n + kTileCols <= N; n += kTileCols)
    gemmTile<NV, kTileCols>(A, lda, mk, init, B + static_cast<size_t>(n) * bn, bk, bn, K,
                            C + static_cast<size_t>(n) * ldc, ldc);
  const float* Bn = B + static_cast<size_t>(n) * bn;
  float* Cn = C + static_cast<size_t>(n) * ldc;
  switch (N - n)
  {
    case 7:
      return gemmTile<NV, 7>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    case 6:
      return gemmTile<NV, 6>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    case 5:
      return gemmTile<NV, 5>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    case 4:
      return gemmTile<NV, 4>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    case 3:
      return gemmTile<NV, 3>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    case 2:
      return gemmTile<NV, 2>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    case 1:
      return gemmTile<NV, 1>(A, lda, mk, init, Bn, bk, bn, K, Cn, ldc);
    default:
      return;
  }
}

void gemmAvx512(const float* A, size_t lda, int M, const float* init, const float* B, size_t bk, size_t bn, int K,
                int N, float* C, size_t ldc)
{
  for (int r0 = 0; r0 < M; r0 += 32)
  {
    const int nr = std::min(32, M - r0);
    const __mmask16 mk[2] = {laneMask(nr), laneMask(nr - 16)};
    const float* ib = init ? init + r0 : nullptr;
    if (nr > 16)
      gemmRowBlock<2>(A + r0, lda, mk, ib, B, bk, bn, K, N, C + r0, ldc);
    else
      gemmRowBlock<1>(A + r0, lda, mk, ib, B, bk, bn, K, N, C + r0, ldc);
  }
}
#endif

// C[:, n] = init + Σ_k A[:, k] · B(k, n) for n < N: A is M × K column-major (leading dimension lda), B(k, n) is
// B[k·bk + n·bn] (so either orientation of a column-major matrix), C is M × N column-major (ldc), init an optional
// column of M values. Entry (r, n) is init[r] followed by fma(A[r, k], B(k, n), ·) for k = 0, 1, …, K − 1.
void gemm(const float* A, size_t lda, int M, const float* init, const float* B, size_t bk, size_t bn, int K, int N,
          float* C, size_t ldc)
{
#if LN_MLP_AVX512
  if (!g_portable_kernels)
    return gemmAvx512(A, lda, M, init, B, bk, bn, K, N, C, ldc);
#endif
  gemmPortable(A, lda, M, init, B, bk, bn, K, N, C, ldc);
}

inline void relu(float* x, size_t n)
{
  for (size_t i = 0; i < n; ++i)
    x[i] = x[i] < 0.f ? 0.f : x[i];  // NaN stays NaN
}

#if LN_MLP_AVX512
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

void transposeAvx512(const float* X, int rows, int cols, float* Y)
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
#endif

// Y (cols × rows, column-major) = Xᵀ for the rows × cols column-major X.
void transpose(const float* __restrict X, int rows, int cols, float* __restrict Y)
{
#if LN_MLP_AVX512
  if (!g_portable_kernels)
    return transposeAvx512(X, rows, cols, Y);
#endif
  const size_t R = static_cast<size_t>(rows), Cn = static_cast<size_t>(cols);
  constexpr size_t kB = 8;
  for (size_t c0 = 0; c0 < Cn; c0 += kB)
    for (size_t r0 = 0; r0 < R; r0 += kB)
    {
      const size_t c1 = std::min(Cn, c0 + kB), r1 = std::min(R, r0 + kB);
      for (size_t r = r0; r < r1; ++r)
        for (size_t c = c0; c < c1; ++c)
          Y[r * Cn + c] = X[c * R + r];
    }
}

// out[r] = Σ_c X[r, c] over the columns of the rows × cols column-major X, in ascending c (a bias gradient).
void sumColumns(const float* __restrict X, size_t rows, size_t cols, float* __restrict out)
{
  std::fill(out, out + rows, 0.f);
  for (size_t c = 0; c < cols; ++c)
    for (size_t r = 0; r < rows; ++r)
      out[r] += X[c * rows + r];
}

// x[i] = 0 wherever the activation a[i] is not positive (the ReLU's derivative).
void maskInactive(float* __restrict x, const float* __restrict a, size_t n)
{
  for (size_t i = 0; i < n; ++i)
    x[i] = a[i] > 0.f ? x[i] : 0.f;
}

// First layer: out = ReLU(W1[:, hot0] + W1[:, hot1] + b1), hot1 < 0 for a single one-hot block.
inline void firstLayer(const float* p, const MlpLayout& L, int h, int hot0, int hot1, float* out)
{
  const float* c0 = p + L.w1 + static_cast<size_t>(hot0) * static_cast<size_t>(h);
  const float* b1 = p + L.b1;
  if (hot1 >= 0)
  {
    const float* c1 = p + L.w1 + static_cast<size_t>(hot1) * static_cast<size_t>(h);
    for (int i = 0; i < h; ++i)
      out[i] = (c0[i] + c1[i]) + b1[i];
  }
  else
    for (int i = 0; i < h; ++i)
      out[i] = c0[i] + b1[i];
  relu(out, static_cast<size_t>(h));
}
}  // namespace

void setPortableKernelsForTesting(bool on)
{
  g_portable_kernels = on;
}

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
struct Mlp::Workspace
{
  FloatBuffer h1, h2;     // hidden × batch, column-major
  FloatBuffer d2, d2t;    // dL/d(h2 pre-activation), hidden × batch, and its transpose (batch × hidden)
  FloatBuffer d1t, d1;    // dL/d(h1 pre-activation), batch × hidden, then hidden × batch
  FloatBuffer w3t;        // W3ᵀ, hidden × outputs
  int batch = 0;
  mutable FloatBuffer p1, p2;  // single-sample predict()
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
  // One column: the portable loop, which skips the zero activations, is the fast one here and, by the fixed
  // FMA sequence, gives exactly what forward() gives for the same input.
  const int h = shape_.hidden, m = shape_.outputs;
  const size_t H = static_cast<size_t>(h);
  const float* p = params_.data();
  Workspace& ws = *ws_;
  ws.p1.resize(H);
  ws.p2.resize(H);
  firstLayer(p, layout_, h, hot0, hot1, ws.p1.data());
  gemmPortable(p + layout_.w2, H, h, p + layout_.b2, ws.p1.data(), 1, H, h, 1, ws.p2.data(), H);
  relu(ws.p2.data(), H);
  gemmPortable(p + layout_.w3, static_cast<size_t>(m), m, p + layout_.b3, ws.p2.data(), 1, H, h, 1, q,
               static_cast<size_t>(m));
}

void Mlp::forward(const int* hot0, const int* hot1, int batch, float* q)
{
  const int h = shape_.hidden, m = shape_.outputs;
  const size_t H = static_cast<size_t>(h);
  const size_t hb = H * static_cast<size_t>(batch);
  const float* p = params_.data();
  Workspace& ws = *ws_;
  ws.batch = batch;
  ws.h1.resize(hb);
  ws.h2.resize(hb);
  last_hot0_.assign(hot0, hot0 + batch);
  last_two_hot_ = hot1 != nullptr;
  if (hot1)
    last_hot1_.assign(hot1, hot1 + batch);
  for (int b = 0; b < batch; ++b)
    firstLayer(p, layout_, h, hot0[b], hot1 ? hot1[b] : -1, ws.h1.data() + static_cast<size_t>(b) * H);
  gemm(p + layout_.w2, H, h, p + layout_.b2, ws.h1.data(), 1, H, h, batch, ws.h2.data(), H);
  relu(ws.h2.data(), hb);
  gemm(p + layout_.w3, static_cast<size_t>(m), m, p + layout_.b3, ws.h2.data(), 1, H, h, batch, q,
       static_cast<size_t>(m));
}

void Mlp::backward(const float* dq, int batch)
{
  const int h = shape_.hidden, m = shape_.outputs;
  const size_t H = static_cast<size_t>(h), M = static_cast<size_t>(m), Bs = static_cast<size_t>(batch);
  const float* p = params_.data();
  float* g = grads_.data();
  Workspace& ws = *ws_;
  if (batch > ws.batch)
    throw ArgumentError("Mlp::backward: batch " + std::to_string(batch) + " exceeds the last forward's " +
                        std::to_string(ws.batch));
  const float* h1 = ws.h1.data();
  const float* h2 = ws.h2.data();

  // Output layer: dW3 = dq · h2ᵀ, db3 = Σ_b dq.
  gemm(dq, M, m, nullptr, h2, H, 1, batch, h, g + layout_.w3, M);
  sumColumns(dq, M, Bs, g + layout_.b3);

  // d2 = W3ᵀ dq, masked by h2 > 0; W3ᵀ is copied out so that its columns are contiguous.
  ws.w3t.resize(H * M);
  transpose(p + layout_.w3, m, h, ws.w3t.data());
  ws.d2.resize(H * Bs);
  ws.d2t.resize(H * Bs);
  float* d2 = ws.d2.data();
  float* d2t = ws.d2t.data();
  gemm(ws.w3t.data(), H, h, nullptr, dq, 1, M, m, batch, d2, H);
  maskInactive(d2, h2, H * Bs);
  transpose(d2, h, batch, d2t);
  sumColumns(d2, H, Bs, g + layout_.b2);

  // dW2 = d2 · h1ᵀ.
  gemm(d2, H, h, nullptr, h1, H, 1, batch, h, g + layout_.w2, H);

  // d1 = W2ᵀ d2 masked by h1 > 0, computed as d1ᵀ = d2ᵀ · W2 so that the kernel reads W2 by columns.
  ws.d1t.resize(Bs * H);
  ws.d1.resize(H * Bs);
  gemm(d2t, Bs, batch, nullptr, p + layout_.w2, 1, H, h, h, ws.d1t.data(), Bs);
  float* d1 = ws.d1.data();
  transpose(ws.d1t.data(), batch, h, d1);
  maskInactive(d1, h1, H * Bs);
  sumColumns(d1, H, Bs, g + layout_.b1);

  // W1: only the hot columns of this batch carry gradient. Clear the columns the previous call wrote, then
  // scatter; the touched list lets a lazy optimiser visit just these columns.
  float* gw1 = g + layout_.w1;
  for (int c : touched_)
    std::fill(gw1 + static_cast<size_t>(c) * H, gw1 + static_cast<size_t>(c + 1) * H, 0.f);
  touched_.clear();
  auto scatter = [&](int col, const float* d) {
    float* gc = gw1 + static_cast<size_t>(col) * H;
    for (size_t j = 0; j < H; ++j)
      gc[j] += d[j];
    touched_.push_back(col);
  };
  for (size_t b = 0; b < Bs; ++b)
  {
    scatter(last_hot0_[b], d1 + b * H);
    if (last_two_hot_)
      scatter(last_hot1_[b], d1 + b * H);
  }
  std::sort(touched_.begin(), touched_.end());
  touched_.erase(std::unique(touched_.begin(), touched_.end()), touched_.end());
}
}  // namespace lifelong_nav
