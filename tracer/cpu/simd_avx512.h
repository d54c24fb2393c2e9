// 16-wide float / int / mask vectors in AVX-512 (the counterpart of simd_avx2.h, same operators):
// masks live in mask registers. Included only inside the AVX-512 kernel's `#pragma GCC target`
// region; internal linkage.
#pragma once

#include <immintrin.h>

#include <cstdint>

namespace kdt::tracer {
namespace {

struct vbool16 {
  __mmask16 m;
  static vbool16 from_bits(unsigned b) { return {__mmask16(b)}; }
  static vbool16 none() { return {0}; }
  unsigned bits() const { return m; }
};
[[gnu::always_inline]] inline vbool16 operator&(vbool16 a, vbool16 b) { return {__mmask16(a.m & b.m)}; }
[[gnu::always_inline]] inline vbool16 operator|(vbool16 a, vbool16 b) { return {__mmask16(a.m | b.m)}; }
[[gnu::always_inline]] inline vbool16 and_not(vbool16 a, vbool16 b) { return {__mmask16(a.m & ~b.m)}; }
[[gnu::always_inline]] inline vbool16 operator!(vbool16 a) { return {__mmask16(~a.m)}; }

struct vfloat16 {
  __m512 v;
  static vfloat16 load(const float* p) { return {_mm512_load_ps(p)}; }
  static vfloat16 loadu(const float* p) { return {_mm512_loadu_ps(p)}; }
  static vfloat16 broadcast(float x) { return {_mm512_set1_ps(x)}; }
  void store(float* p) const { _mm512_store_ps(p, v); }
};
[[gnu::always_inline]] inline vfloat16 operator+(vfloat16 a, vfloat16 b) { return {_mm512_add_ps(a.v, b.v)}; }
[[gnu::always_inline]] inline vfloat16 operator-(vfloat16 a, vfloat16 b) { return {_mm512_sub_ps(a.v, b.v)}; }
[[gnu::always_inline]] inline vfloat16 operator*(vfloat16 a, vfloat16 b) { return {_mm512_mul_ps(a.v, b.v)}; }
[[gnu::always_inline]] inline vfloat16 operator/(vfloat16 a, vfloat16 b) { return {_mm512_div_ps(a.v, b.v)}; }
[[gnu::always_inline]] inline vfloat16 abs(vfloat16 a) { return {_mm512_abs_ps(a.v)}; }
[[gnu::always_inline]] inline vfloat16 max(vfloat16 a, vfloat16 b) { return {_mm512_max_ps(a.v, b.v)}; }
[[gnu::always_inline]] inline vfloat16 min(vfloat16 a, vfloat16 b) { return {_mm512_min_ps(a.v, b.v)}; }
[[gnu::always_inline]] inline vbool16 operator<(vfloat16 a, vfloat16 b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_LT_OQ)}; }
[[gnu::always_inline]] inline vbool16 operator>(vfloat16 a, vfloat16 b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_GT_OQ)}; }
[[gnu::always_inline]] inline vbool16 operator<=(vfloat16 a, vfloat16 b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_LE_OQ)}; }
[[gnu::always_inline]] inline vbool16 operator>=(vfloat16 a, vfloat16 b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_GE_OQ)}; }
[[gnu::always_inline]] inline vbool16 operator==(vfloat16 a, vfloat16 b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_EQ_OQ)}; }
[[gnu::always_inline]] inline vbool16 operator!=(vfloat16 a, vfloat16 b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_NEQ_UQ)}; }
[[gnu::always_inline]] inline vfloat16 select(vbool16 m, vfloat16 a, vfloat16 b) { return {_mm512_mask_blend_ps(m.m, b.v, a.v)}; }

struct vint16 {
  __m512i v;
  static vint16 load(const int32_t* p) { return {_mm512_load_si512(p)}; }
  static vint16 broadcast(int32_t x) { return {_mm512_set1_epi32(x)}; }
  static vint16 iota() { return {_mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)}; }
  void store(int32_t* p) const { _mm512_store_si512(p, v); }
  void store(uint32_t* p) const { _mm512_store_si512(p, v); }
};
[[gnu::always_inline]] inline vint16 operator+(vint16 a, vint16 b) { return {_mm512_add_epi32(a.v, b.v)}; }
[[gnu::always_inline]] inline vint16 operator&(vint16 a, vint16 b) { return {_mm512_and_si512(a.v, b.v)}; }
[[gnu::always_inline]] inline vint16 operator>>(vint16 a, int s) { return {_mm512_srli_epi32(a.v, unsigned(s))}; }
[[gnu::always_inline]] inline vbool16 operator==(vint16 a, vint16 b) { return {_mm512_cmpeq_epi32_mask(a.v, b.v)}; }
[[gnu::always_inline]] inline vbool16 operator<(vint16 a, vint16 b) { return {_mm512_cmplt_epi32_mask(a.v, b.v)}; }
[[gnu::always_inline]] inline vint16 select(vbool16 m, vint16 a, vint16 b) { return {_mm512_mask_blend_epi32(m.m, b.v, a.v)}; }
[[gnu::always_inline]] inline vfloat16 as_float(vint16 a) { return {_mm512_castsi512_ps(a.v)}; }
[[gnu::always_inline]] inline vint16 to_ints(vbool16 m) { return {_mm512_movm_epi32(m.m)}; }
[[gnu::always_inline]] inline vbool16 sign_lanes(vint16 a) { return {_mm512_movepi32_mask(a.v)}; }

}  // namespace
}  // namespace kdt::tracer
