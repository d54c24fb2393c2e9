// Breadth-first layout of the built tree into the file's node and reference arrays.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "builder/tmp_tree.h"
#include "format/layout.h"

namespace kdt::builder {

struct LayoutResult {
  std::vector<format::Node> nodes;
  std::vector<uint32_t> leaf_refs;
  uint32_t max_depth = 0;  // deepest leaf, root = 0
  uint32_t leaf_count = 0, empty_leaf_count = 0;
};

// Node 0 is the root; the children of inner node i sit at first_child(i) and first_child(i)+1,
// with first_child(i) > i, the first below the plane. Leaves list their references
// consecutively, in breadth-first order of the leaves. Throws std::length_error when a count
// does not fit the node's 30-bit payload. Consumes the tree: each subtree is freed once laid out.
LayoutResult bfs_layout(std::unique_ptr<TmpNode> root);

}  // namespace kdt::builder
