// Adam, written so that the dense and the lazy step share one element-wise rule.
#include "lifelong_nav/adam.h"

#include <algorithm>
#include <cmath>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace lifelong_nav
{
Adam::Adam(size_t num_params, const AdamConfig& config) : config_(config), m_(num_params, 0.f), v_(num_params, 0.f)
{}

// θ ← θ − α/(1−β1^t) · m / (√v/√(1−β2^t) + ε): the textbook m̂/(√v̂+ε) with the bias corrections folded into
// two scalars, so the loop is a plain vectorisable sweep.
//
// With AVX-512 the square root and the division come from the hardware estimates (vrsqrt14ps, vrcp14ps, 14 bits)
// refined by one Newton step each, to within a few ulp of the IEEE operations. Those two operations share one
// divider and made Adam a fifth of a paper-profile update; the estimates run on the FMA ports. The element-wise
// rule is the same for every element and lane, so a dense and a lazy step on the same column agree exactly and a
// seeded run is reproducible; a build without AVX-512 uses the IEEE sqrt and division.
void Adam::update(float* params, const float* grads, size_t begin, size_t end, float step_size, float inv_sqrt_c2)
{
  const float b1 = static_cast<float>(config_.beta1), b2 = static_cast<float>(config_.beta2);
  // 1 − β in double: 1.f − 0.999f would be off by 1.3e-5 relative (cancellation).
  const float one_b1 = static_cast<float>(1.0 - config_.beta1), one_b2 = static_cast<float>(1.0 - config_.beta2);
  const float eps = static_cast<float>(config_.epsilon);
  float* __restrict p = params;
  const float* __restrict g = grads;
  float* __restrict m = m_.data();
  float* __restrict v = v_.data();
#if defined(__AVX512F__)
  const __m512 vb1 = _mm512_set1_ps(b1), vb2 = _mm512_set1_ps(b2), vo1 = _mm512_set1_ps(one_b1),
               vo2 = _mm512_set1_ps(one_b2), veps = _mm512_set1_ps(eps), vstep = _mm512_set1_ps(step_size),
               vc2 = _mm512_set1_ps(inv_sqrt_c2), half = _mm512_set1_ps(0.5f), one = _mm512_set1_ps(1.f),
               two = _mm512_set1_ps(2.f), zero = _mm512_setzero_ps();
  for (size_t i = begin; i < end; i += 16)
  {
    const size_t left = end - i;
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
#else
  // One fused, vectorised sweep (-fno-math-errno lets sqrt vectorise; no FP contraction), element-wise and in
  // the same order for every element, so a dense step and a lazy step on the same column give the same numbers.
  for (size_t i = begin; i < end; ++i)
  {
    const float gi = g[i];
    const float mi = b1 * m[i] + one_b1 * gi;
    const float vi = b2 * v[i] + one_b2 * (gi * gi);
    m[i] = mi;
    v[i] = vi;
    p[i] -= step_size * mi / (std::sqrt(vi) * inv_sqrt_c2 + eps);
  }
#endif
}

void Adam::step(float* params, const float* grads)
{
  ++t_;
  beta1_pow_ *= config_.beta1;
  beta2_pow_ *= config_.beta2;
  const float step_size = static_cast<float>(config_.learning_rate / (1.0 - beta1_pow_));
  const float inv_sqrt_c2 = static_cast<float>(1.0 / std::sqrt(1.0 - beta2_pow_));
  update(params, grads, 0, m_.size(), step_size, inv_sqrt_c2);
}

void Adam::stepSparse(float* params, const float* grads, size_t sparse_begin, size_t rows,
                      const std::vector<int>& columns, size_t dense_begin)
{
  ++t_;
  beta1_pow_ *= config_.beta1;
  beta2_pow_ *= config_.beta2;
  const float step_size = static_cast<float>(config_.learning_rate / (1.0 - beta1_pow_));
  const float inv_sqrt_c2 = static_cast<float>(1.0 / std::sqrt(1.0 - beta2_pow_));
  for (int c : columns)
  {
    const size_t b = sparse_begin + static_cast<size_t>(c) * rows;
    update(params, grads, b, b + rows, step_size, inv_sqrt_c2);
  }
  update(params, grads, dense_begin, m_.size(), step_size, inv_sqrt_c2);
}
}  // namespace lifelong_nav
