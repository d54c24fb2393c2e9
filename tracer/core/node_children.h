// An inner node's children as the traversal reads them. A file's inner node names its first child
// (format::Node: bits = first_child << 2 | axis). The tracer's copies of the nodes (TreeRef::
// marked_children, built by tracer/node_lines.h) also say which children are empty leaves:
//   bits = first_child << 4 | above_empty << 3 | below_empty << 2 | axis
// so that a ray whose path crosses both children goes straight to the other one instead of
// visiting an empty leaf (one traversal step, and a push, fewer), with no load of the children.
// On the file's own nodes the core reads the two children to know the same.
#pragma once

#include <cstdint>

#include "format/layout.h"
#include "tracer/core/hd.h"
#include "tracer/core/loads.h"
#include "tracer/core/tree_ref.h"

namespace kdt::tracer {

// Where a marked node's first child starts in its word, and the two marks below it.
inline constexpr uint32_t kMarkedChildShift = 4;
inline constexpr uint32_t kBelowEmptyBit = 4, kAboveEmptyBit = 8;
// Marked copies hold at most this many nodes (first_child has 28 bits).
inline constexpr uint32_t kMaxMarkedNodes = 1u << (32 - kMarkedChildShift);

KDT_HD bool is_empty_leaf(format::Node n) { return n.is_leaf() && n.ref_count() == 0; }

// kMarked: TreeRef::marked_children, as a template argument (see traverse_stack).
template <bool kMarked>
KDT_HD uint32_t first_child_of(format::Node inner) {
  return inner.bits >> (kMarked ? kMarkedChildShift : 2);
}
// The same, reading the encoding from TREE (for walks outside the traversal loop).
KDT_HD uint32_t first_child_of(const TreeRef& tree, format::Node inner) {
  return tree.marked_children ? first_child_of<true>(inner) : first_child_of<false>(inner);
}

struct EmptyChildren {
  bool below, above;
};

// Which children of INNER (whose first child is BELOW) are empty leaves.
template <bool kMarked>
KDT_HD EmptyChildren empty_children(const format::Node* nodes, format::Node inner, uint32_t below) {
  if (kMarked) return {(inner.bits & kBelowEmptyBit) != 0, (inner.bits & kAboveEmptyBit) != 0};
  return {is_empty_leaf(load_node(&nodes[below])), is_empty_leaf(load_node(&nodes[below + 1]))};
}
KDT_HD EmptyChildren empty_children(const TreeRef& tree, format::Node inner, uint32_t below) {
  return tree.marked_children ? empty_children<true>(tree.nodes, inner, below)
                              : empty_children<false>(tree.nodes, inner, below);
}

// INNER (axis, split) with its first child at BELOW, in the marked encoding.
inline format::Node marked_inner(format::Node inner, uint32_t below, EmptyChildren empty) {
  format::Node n = inner;
  n.bits = (below << kMarkedChildShift) | (empty.above ? kAboveEmptyBit : 0u) | (empty.below ? kBelowEmptyBit : 0u) | inner.axis();
  return n;
}

}  // namespace kdt::tracer
