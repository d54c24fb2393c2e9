// What the traversal core sees of a tree: raw pointers into host memory (a mapped file) or into
// device memory (sections copied to the GPU), plus the few scalars of the scene section.
#pragma once

#include <cstdint>

#include "format/layout.h"

namespace kdt::tracer {

struct TreeRef {
  const format::Node* nodes = nullptr;
  const uint32_t* leaf_refs = nullptr;
  const format::TriangleRecord* triangles = nullptr;
  const uint32_t* face_ids = nullptr;  // null = identity
  float bounds_min[3] = {0, 0, 0};
  float bounds_max[3] = {0, 0, 0};
  float frame_origin[3] = {0, 0, 0};
  uint32_t max_depth = 0;
  // Section sizes (elements), for back ends that adapt to the tree's footprint; the core ignores them.
  uint32_t ref_count = 0, triangle_count = 0;

  KDT_HD uint32_t face_id(uint32_t record) const { return face_ids ? face_ids[record] : record; }
};

}  // namespace kdt::tracer
