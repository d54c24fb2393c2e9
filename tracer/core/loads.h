// How the core reads the tree arrays: plain loads on the host; on the device, whole records in
// wide read-only loads (a node as one 8-byte uint2, a 96-byte triangle record as six 16-byte
// float4), so that each visit issues one or six load instructions instead of two or twenty-four.
// Sections are 64-byte aligned in the file and 256-byte aligned on the device.
#pragma once

#include <cstdint>

#include "format/layout.h"
#include "tracer/core/hd.h"

namespace kdt::tracer {

KDT_HD format::Node load_node(const format::Node* p) {
#if defined(__CUDA_ARCH__)
  const uint2 v = __ldg(reinterpret_cast<const uint2*>(p));
  format::Node n;
  n.first_ref = v.x;
  n.bits = v.y;
  return n;
#else
  return *p;
#endif
}

KDT_HD uint32_t load_ref(const uint32_t* p) {
#if defined(__CUDA_ARCH__)
  return __ldg(p);
#else
  return *p;
#endif
}

#if defined(__CUDA_ARCH__)
KDT_HD format::TriangleRecord load_triangle(const format::TriangleRecord* p) {
  static_assert(sizeof(format::TriangleRecord) == 6 * sizeof(float4));
  const float4* q = reinterpret_cast<const float4*>(p);
  float f[24];
#pragma unroll
  for (int k = 0; k < 6; ++k) {  // constant indices after unrolling: f stays in registers
    const float4 v = __ldg(q + k);
    f[4 * k] = v.x;
    f[4 * k + 1] = v.y;
    f[4 * k + 2] = v.z;
    f[4 * k + 3] = v.w;
  }
  format::TriangleRecord t;
#pragma unroll
  for (int e = 0; e < 3; ++e)
#pragma unroll
    for (int j = 0; j < 6; ++j) t.edge[e][j] = f[6 * e + j];
#pragma unroll
  for (int j = 0; j < 3; ++j) {
    t.v0[j] = f[18 + j];
    t.normal[j] = f[21 + j];
  }
  return t;
}
#else
// The host reads the record in place (a by-value copy costs 96 bytes of stack traffic per test).
KDT_HD const format::TriangleRecord& load_triangle(const format::TriangleRecord* p) { return *p; }
#endif

// a[axis] for a three-element array, by selection rather than a run-time index, so that on the
// device the array stays in registers instead of going to local memory. On the host a plain index
// (g++ turns the selection into unpredictable branches on the split axis).
template <class T>
KDT_HD T select_axis(const T (&a)[3], uint32_t axis) {
#if defined(__CUDA_ARCH__)
  return axis == 0 ? a[0] : (axis == 1 ? a[1] : a[2]);
#else
  return a[axis];
#endif
}

}  // namespace kdt::tracer
