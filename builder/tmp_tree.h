// The tree as the recursion builds it, before it is laid out breadth-first for the file.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

namespace kdt::builder {

struct TmpNode {
  int axis = 3;  // 0, 1, 2: inner node split on that axis; 3: leaf
  float split = 0;
  std::unique_ptr<TmpNode> child[2];  // below / above the plane
  std::vector<uint32_t> refs;         // leaf: record indices, ascending

  bool is_leaf() const { return axis == 3; }
};

}  // namespace kdt::builder
