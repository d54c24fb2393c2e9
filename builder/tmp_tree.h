// The tree as the recursion builds it, before it is laid out breadth-first for the file: nodes
// of more than builder/sweep_build.cpp's kSequentialSubtree references as TmpNodes (40 bytes a
// node, one allocation per pair of children), the subtrees below them compacted (8 bytes a node,
// its references in one array), so that on large meshes the tree held until the layout is a
// fraction of the mesh.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

namespace kdt::builder {

// A built subtree in preorder (an inner node's child below the plane follows it). Node words:
// leaf: 3 | reference count << 2, payload = its first reference in REFS; inner: axis | index of
// the child above << 2, payload = the split's float bits.
struct CompactSubtree {
  struct Node {
    uint32_t word, payload;
  };
  std::vector<Node> nodes;
  std::vector<uint32_t> refs;
};

// A node word: LOW (the axis, or 3 for a leaf) | HIGH << 2, HIGH at most 30 bits.
inline uint32_t compact_word(uint32_t low, size_t high) {
  if (high > (size_t(1) << 30) - 1) throw std::length_error("kdbuild: a subtree too large to compact");
  return low | uint32_t(high) << 2;
}

struct TmpNode {
  int axis = 3;  // 0, 1, 2: inner node split on that axis; 3: leaf; 4: a compacted subtree
  float split = 0;
  uint32_t ref_count = 0;                   // leaf: its references
  std::unique_ptr<TmpNode[]> children;      // inner: below and above the plane
  std::unique_ptr<uint32_t[]> refs;         // leaf: ref_count record indices, ascending
  std::unique_ptr<CompactSubtree> compact;  // axis 4: the subtree rooted here

  bool is_leaf() const { return axis == 3; }
  bool is_compact() const { return axis == 4; }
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
