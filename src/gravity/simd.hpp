// gravity (internal): a few SIMD value types for the tree kernels — 16, 8 or 4 floats — with the
// operations the kernels need. Each translation unit that includes this is compiled for one instruction
// set (see CMakeLists.txt); the type matching the compiler's target flags is the one defined.
#pragma once

#include <immintrin.h>

#include <cstdint>

namespace gravel::gravity::simd {

// Each instruction set's types live in their own inline namespace: the same names are defined differently
// in differently compiled translation units, and distinct mangled names keep that legal (no ODR clash).
#if defined(__AVX512F__)
inline namespace avx512 {
/// 16 floats in a ZMM register.
struct Floats {
  static constexpr int width = 16;
  __m512 v;
  Floats() = default;
  Floats(__m512 x) : v(x) {}
  explicit Floats(float x) : v(_mm512_set1_ps(x)) {}
  static Floats load(const float* p) { return _mm512_loadu_ps(p); }
  void store(float* p) const { _mm512_storeu_ps(p, v); }
  friend Floats operator+(Floats a, Floats b) { return _mm512_add_ps(a.v, b.v); }
  friend Floats operator-(Floats a, Floats b) { return _mm512_sub_ps(a.v, b.v); }
  friend Floats operator*(Floats a, Floats b) { return _mm512_mul_ps(a.v, b.v); }
  Floats& operator+=(Floats b) { return *this = *this + b; }
  Floats& operator-=(Floats b) { return *this = *this - b; }
  using Mask = __mmask16;
  friend Mask operator<(Floats a, Floats b) { return _mm512_cmp_ps_mask(a.v, b.v, _CMP_LT_OQ); }
  friend Mask operator>(Floats a, Floats b) { return _mm512_cmp_ps_mask(a.v, b.v, _CMP_GT_OQ); }
};
inline Floats fma(Floats a, Floats b, Floats c) {
  return _mm512_fmadd_ps(a.v, b.v, c.v);
}
inline Floats select(Floats::Mask m, Floats yes, Floats no) {
  return _mm512_mask_blend_ps(m, no.v, yes.v);
}
inline bool any(Floats::Mask m) {
  return m != 0;
}
inline Floats::Mask mask_and(Floats::Mask a, Floats::Mask b) {
  return a & b;
}
inline float reduce_add(Floats a) {
  return _mm512_reduce_add_ps(a.v);
}
/// 1/sqrt(x) to ~23 bits: the 14-bit estimate and one Newton step. x = 0 gives +inf (callers mask it).
inline Floats rsqrt(Floats x) {
  const __m512 y = _mm512_rsqrt14_ps(x.v);
  const __m512 yy = _mm512_mul_ps(y, y);
  return _mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(0.5f), y),
                       _mm512_fnmadd_ps(x.v, yy, _mm512_set1_ps(3.0f)));
}
/// 1/x to ~23 bits: the 14-bit estimate and one Newton step.
inline Floats reciprocal(Floats x) {
  const __m512 y = _mm512_rcp14_ps(x.v);
  return _mm512_mul_ps(y, _mm512_fnmadd_ps(x.v, y, _mm512_set1_ps(2.0f)));
}
/// 16 int32 lanes (particle indices), to single out a particle's pair with itself.
struct Indices {
  __m512i v;
  static Indices load(const std::int32_t* p) { return {_mm512_loadu_si512(p)}; }
  static Indices broadcast(std::int32_t x) { return {_mm512_set1_epi32(x)}; }
};
inline Floats::Mask equal(Indices a, Indices b) {
  return _mm512_cmpeq_epi32_mask(a.v, b.v);
}
inline Floats::Mask mask_and_not(Floats::Mask a, Floats::Mask b) {
  return a & static_cast<Floats::Mask>(~b);
}
inline constexpr const char* isa_name = "avx512";
}  // namespace avx512
#elif defined(__AVX2__) && defined(__FMA__)
inline namespace avx2 {
/// 8 floats in a YMM register.
struct Floats {
  static constexpr int width = 8;
  __m256 v;
  Floats() = default;
  Floats(__m256 x) : v(x) {}
  explicit Floats(float x) : v(_mm256_set1_ps(x)) {}
  static Floats load(const float* p) { return _mm256_loadu_ps(p); }
  void store(float* p) const { _mm256_storeu_ps(p, v); }
  friend Floats operator+(Floats a, Floats b) { return _mm256_add_ps(a.v, b.v); }
  friend Floats operator-(Floats a, Floats b) { return _mm256_sub_ps(a.v, b.v); }
  friend Floats operator*(Floats a, Floats b) { return _mm256_mul_ps(a.v, b.v); }
  Floats& operator+=(Floats b) { return *this = *this + b; }
  Floats& operator-=(Floats b) { return *this = *this - b; }
  using Mask = __m256;
  friend Mask operator<(Floats a, Floats b) { return _mm256_cmp_ps(a.v, b.v, _CMP_LT_OQ); }
  friend Mask operator>(Floats a, Floats b) { return _mm256_cmp_ps(a.v, b.v, _CMP_GT_OQ); }
};
inline Floats fma(Floats a, Floats b, Floats c) {
  return _mm256_fmadd_ps(a.v, b.v, c.v);
}
inline Floats select(Floats::Mask m, Floats yes, Floats no) {
  return _mm256_blendv_ps(no.v, yes.v, m);
}
inline bool any(Floats::Mask m) {
  return _mm256_movemask_ps(m) != 0;
}
inline Floats::Mask mask_and(Floats::Mask a, Floats::Mask b) {
  return _mm256_and_ps(a, b);
}
inline float reduce_add(Floats a) {
  const __m128 s = _mm_add_ps(_mm256_castps256_ps128(a.v), _mm256_extractf128_ps(a.v, 1));
  const __m128 t = _mm_add_ps(s, _mm_movehl_ps(s, s));
  return _mm_cvtss_f32(_mm_add_ss(t, _mm_shuffle_ps(t, t, 1)));
}
/// 1/sqrt(x) to ~22 bits: the 12-bit estimate and one Newton step.
inline Floats rsqrt(Floats x) {
  const __m256 y = _mm256_rsqrt_ps(x.v);
  const __m256 yy = _mm256_mul_ps(y, y);
  return _mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(0.5f), y),
                       _mm256_fnmadd_ps(x.v, yy, _mm256_set1_ps(3.0f)));
}
/// 1/x to ~22 bits: the 12-bit estimate and one Newton step.
inline Floats reciprocal(Floats x) {
  const __m256 y = _mm256_rcp_ps(x.v);
  return _mm256_mul_ps(y, _mm256_fnmadd_ps(x.v, y, _mm256_set1_ps(2.0f)));
}
/// 8 int32 lanes (particle indices), to single out a particle's pair with itself.
struct Indices {
  __m256i v;
  static Indices load(const std::int32_t* p) {
    return {_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p))};
  }
  static Indices broadcast(std::int32_t x) { return {_mm256_set1_epi32(x)}; }
};
inline Floats::Mask equal(Indices a, Indices b) {
  return _mm256_castsi256_ps(_mm256_cmpeq_epi32(a.v, b.v));
}
inline Floats::Mask mask_and_not(Floats::Mask a, Floats::Mask b) {
  return _mm256_andnot_ps(b, a);
}
inline constexpr const char* isa_name = "avx2";
}  // namespace avx2
#else
inline namespace sse2 {
/// 4 floats in an XMM register (SSE2: every x86-64 CPU).
struct Floats {
  static constexpr int width = 4;
  __m128 v;
  Floats() = default;
  Floats(__m128 x) : v(x) {}
  explicit Floats(float x) : v(_mm_set1_ps(x)) {}
  static Floats load(const float* p) { return _mm_loadu_ps(p); }
  void store(float* p) const { _mm_storeu_ps(p, v); }
  friend Floats operator+(Floats a, Floats b) { return _mm_add_ps(a.v, b.v); }
  friend Floats operator-(Floats a, Floats b) { return _mm_sub_ps(a.v, b.v); }
  friend Floats operator*(Floats a, Floats b) { return _mm_mul_ps(a.v, b.v); }
  Floats& operator+=(Floats b) { return *this = *this + b; }
  Floats& operator-=(Floats b) { return *this = *this - b; }
  using Mask = __m128;
  friend Mask operator<(Floats a, Floats b) { return _mm_cmplt_ps(a.v, b.v); }
  friend Mask operator>(Floats a, Floats b) { return _mm_cmpgt_ps(a.v, b.v); }
};
inline Floats fma(Floats a, Floats b, Floats c) {
  return _mm_add_ps(_mm_mul_ps(a.v, b.v), c.v);
}
inline Floats select(Floats::Mask m, Floats yes, Floats no) {
  return _mm_or_ps(_mm_and_ps(m, yes.v), _mm_andnot_ps(m, no.v));
}
inline bool any(Floats::Mask m) {
  return _mm_movemask_ps(m) != 0;
}
inline Floats::Mask mask_and(Floats::Mask a, Floats::Mask b) {
  return _mm_and_ps(a, b);
}
inline float reduce_add(Floats a) {
  const __m128 t = _mm_add_ps(a.v, _mm_movehl_ps(a.v, a.v));
  return _mm_cvtss_f32(_mm_add_ss(t, _mm_shuffle_ps(t, t, 1)));
}
/// 1/sqrt(x) to ~22 bits: the 12-bit estimate and one Newton step.
inline Floats rsqrt(Floats x) {
  const __m128 y = _mm_rsqrt_ps(x.v);
  const __m128 yy = _mm_mul_ps(y, y);
  return _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(0.5f), y), _mm_sub_ps(_mm_set1_ps(3.0f), _mm_mul_ps(x.v, yy)));
}
/// 1/x to ~22 bits: the 12-bit estimate and one Newton step.
inline Floats reciprocal(Floats x) {
  const __m128 y = _mm_rcp_ps(x.v);
  return _mm_mul_ps(y, _mm_sub_ps(_mm_set1_ps(2.0f), _mm_mul_ps(x.v, y)));
}
/// 4 int32 lanes (particle indices), to single out a particle's pair with itself.
struct Indices {
  __m128i v;
  static Indices load(const std::int32_t* p) {
    return {_mm_loadu_si128(reinterpret_cast<const __m128i*>(p))};
  }
  static Indices broadcast(std::int32_t x) { return {_mm_set1_epi32(x)}; }
};
inline Floats::Mask equal(Indices a, Indices b) {
  return _mm_castsi128_ps(_mm_cmpeq_epi32(a.v, b.v));
}
inline Floats::Mask mask_and_not(Floats::Mask a, Floats::Mask b) {
  return _mm_andnot_ps(b, a);
}
inline constexpr const char* isa_name = "sse2";
}  // namespace sse2
#endif

}  // namespace gravel::gravity::simd
