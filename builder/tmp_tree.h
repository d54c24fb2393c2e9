// The tree as the recursion builds it, before it is laid out breadth-first for the file. Compact
// (32 bytes a node, one allocation per pair of children, none for an empty leaf): on large meshes
// this tree is the largest thing the build holds besides the mesh.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

namespace kdt::builder {

struct TmpNode {
  int axis = 3;  // 0, 1, 2: inner node split on that axis; 3: leaf
  float split = 0;
  uint32_t ref_count = 0;                // leaf: its references
  std::unique_ptr<TmpNode[]> children;   // inner: below and above the plane
  std::unique_ptr<uint32_t[]> refs;      // leaf: ref_count record indices, ascending

  bool is_leaf() const { return axis == 3; }
};

// Makes OUT an inner node split at POS on AXIS; returns its two children (below, above).
inline TmpNode* make_inner(TmpNode& out, int axis, float pos) {
  out.axis = axis;
  out.split = pos;
  out.children = std::make_unique<TmpNode[]>(2);
  return out.children.get();
}

// The progress share of the child below out of its parent's WEIGHT: in proportion to references.
inline double share_below(double weight, size_t below, size_t above) {
  const double total = double(below + above);
  return total > 0 ? weight * double(below) / total : weight / 2;
}

}  // namespace kdt::builder
