// 8-wide float / int / mask vectors in AVX2 (Embree's vfloat8 / vint8 / vboolf8 idea): the lane
// driver (lane_driver.h) and the 8-wide leaf-block test are written once against these types, and
// each instruction set supplies them. Included only inside a `#pragma GCC target` region of a lane
// kernel's file (AVX2, or AVX-512, whose VL extension runs the same 256-bit instructions); all of
// it has internal linkage, so the two regions' copies never merge at link time.
//
// Operators round exactly as the scalar expressions they stand for (IEEE, no contraction), and
// min / max / select keep the scalar core's operand order, so that the lanes decide bit for bit as
// tracer/core/traverse_stack.h does.
#pragma once

#include <immintrin.h>

#include <cstdint>

namespace kdt::tracer {
namespace {

// A mask: all-ones / all-zero lanes (AVX2 has no mask registers).
struct vbool8 {
  __m256 m;
  static vbool8 from_bits(unsigned b) {
    const __m256i lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    return {_mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(int(b)), lane_bit), lane_bit))};
  }
  static vbool8 none() { return {_mm256_setzero_ps()}; }
  unsigned bits() const { return unsigned(_mm256_movemask_ps(m)); }
};
[[gnu::always_inline]] inline vbool8 operator&(vbool8 a, vbool8 b) { return {_mm256_and_ps(a.m, b.m)}; }
[[gnu::always_inline]] inline vbool8 operator|(vbool8 a, vbool8 b) { return {_mm256_or_ps(a.m, b.m)}; }
// A and not B.
[[gnu::always_inline]] inline vbool8 and_not(vbool8 a, vbool8 b) { return {_mm256_andnot_ps(b.m, a.m)}; }
[[gnu::always_inline]] inline vbool8 operator!(vbool8 a) {
  return {_mm256_andnot_ps(a.m, _mm256_castsi256_ps(_mm256_set1_epi32(-1)))};
}

struct vfloat8 {
  __m256 v;
  static vfloat8 load(const float* p) { return {_mm256_load_ps(p)}; }
  static vfloat8 loadu(const float* p) { return {_mm256_loadu_ps(p)}; }
  static vfloat8 broadcast(float x) { return {_mm256_set1_ps(x)}; }
  void store(float* p) const { _mm256_store_ps(p, v); }
};
[[gnu::always_inline]] inline vfloat8 operator+(vfloat8 a, vfloat8 b) { return {_mm256_add_ps(a.v, b.v)}; }
[[gnu::always_inline]] inline vfloat8 operator-(vfloat8 a, vfloat8 b) { return {_mm256_sub_ps(a.v, b.v)}; }
[[gnu::always_inline]] inline vfloat8 operator*(vfloat8 a, vfloat8 b) { return {_mm256_mul_ps(a.v, b.v)}; }
[[gnu::always_inline]] inline vfloat8 operator/(vfloat8 a, vfloat8 b) { return {_mm256_div_ps(a.v, b.v)}; }
[[gnu::always_inline]] inline vfloat8 abs(vfloat8 a) {
  return {_mm256_and_ps(a.v, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff)))};
}
// a > b ? a : b and a < b ? a : b, per lane (max_f / min_f).
[[gnu::always_inline]] inline vfloat8 max(vfloat8 a, vfloat8 b) { return {_mm256_max_ps(a.v, b.v)}; }
[[gnu::always_inline]] inline vfloat8 min(vfloat8 a, vfloat8 b) { return {_mm256_min_ps(a.v, b.v)}; }
// Ordered comparisons (false on NaN), and != true on NaN, as in C++.
[[gnu::always_inline]] inline vbool8 operator<(vfloat8 a, vfloat8 b) { return {_mm256_cmp_ps(a.v, b.v, _CMP_LT_OQ)}; }
[[gnu::always_inline]] inline vbool8 operator>(vfloat8 a, vfloat8 b) { return {_mm256_cmp_ps(a.v, b.v, _CMP_GT_OQ)}; }
[[gnu::always_inline]] inline vbool8 operator<=(vfloat8 a, vfloat8 b) { return {_mm256_cmp_ps(a.v, b.v, _CMP_LE_OQ)}; }
[[gnu::always_inline]] inline vbool8 operator>=(vfloat8 a, vfloat8 b) { return {_mm256_cmp_ps(a.v, b.v, _CMP_GE_OQ)}; }
[[gnu::always_inline]] inline vbool8 operator==(vfloat8 a, vfloat8 b) { return {_mm256_cmp_ps(a.v, b.v, _CMP_EQ_OQ)}; }
[[gnu::always_inline]] inline vbool8 operator!=(vfloat8 a, vfloat8 b) { return {_mm256_cmp_ps(a.v, b.v, _CMP_NEQ_UQ)}; }
// M ? a : b, per lane.
[[gnu::always_inline]] inline vfloat8 select(vbool8 m, vfloat8 a, vfloat8 b) { return {_mm256_blendv_ps(b.v, a.v, m.m)}; }

struct vint8 {
  __m256i v;
  static vint8 load(const int32_t* p) { return {_mm256_load_si256(reinterpret_cast<const __m256i*>(p))}; }
  static vint8 broadcast(int32_t x) { return {_mm256_set1_epi32(x)}; }
  static vint8 iota() { return {_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)}; }
  void store(int32_t* p) const { _mm256_store_si256(reinterpret_cast<__m256i*>(p), v); }
  void store(uint32_t* p) const { _mm256_store_si256(reinterpret_cast<__m256i*>(p), v); }
};
[[gnu::always_inline]] inline vint8 operator+(vint8 a, vint8 b) { return {_mm256_add_epi32(a.v, b.v)}; }
[[gnu::always_inline]] inline vint8 operator&(vint8 a, vint8 b) { return {_mm256_and_si256(a.v, b.v)}; }
[[gnu::always_inline]] inline vint8 operator>>(vint8 a, int s) { return {_mm256_srli_epi32(a.v, s)}; }  // logical
[[gnu::always_inline]] inline vbool8 operator==(vint8 a, vint8 b) { return {_mm256_castsi256_ps(_mm256_cmpeq_epi32(a.v, b.v))}; }
[[gnu::always_inline]] inline vbool8 operator<(vint8 a, vint8 b) { return {_mm256_castsi256_ps(_mm256_cmpgt_epi32(b.v, a.v))}; }
[[gnu::always_inline]] inline vint8 select(vbool8 m, vint8 a, vint8 b) {
  return {_mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(b.v), _mm256_castsi256_ps(a.v), m.m))};
}
// The bits of an int vector as floats (a node's split is its low word).
[[gnu::always_inline]] inline vfloat8 as_float(vint8 a) { return {_mm256_castsi256_ps(a.v)}; }
// A mask as -1 / 0 ints, and back from ints whose sign bit is the mask (for lane state in memory).
[[gnu::always_inline]] inline vint8 to_ints(vbool8 m) { return {_mm256_castps_si256(m.m)}; }
[[gnu::always_inline]] inline vbool8 sign_lanes(vint8 a) { return {_mm256_castsi256_ps(a.v)}; }

// Stores the low and high 128-bit halves of A at LO and HI (16-byte aligned).
[[gnu::always_inline]] inline void store_halves(vfloat8 a, float* lo, float* hi) {
  _mm_store_ps(lo, _mm256_castps256_ps128(a.v));
  _mm_store_ps(hi, _mm256_extractf128_ps(a.v, 1));
}

}  // namespace
}  // namespace kdt::tracer
