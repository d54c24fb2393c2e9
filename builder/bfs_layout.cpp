#include "builder/bfs_layout.h"

#include <stdexcept>
#include <utility>

namespace kdt::builder {

LayoutResult bfs_layout(const TmpNode& root) {
  LayoutResult out;
  // The queue is the output order: entry i is node i, with its depth.
  std::vector<std::pair<const TmpNode*, uint32_t>> queue{{&root, 0}};
  for (size_t i = 0; i < queue.size(); ++i) {
    const auto [node, depth] = queue[i];
    if (node->is_leaf()) {
      const size_t count = node->refs.size();
      if (count > format::kMaxNodePayload || out.leaf_refs.size() > UINT32_MAX - count)
        throw std::length_error("kdbuild: a leaf or the reference list is too large for the format");
      out.nodes.push_back(format::Node::make_leaf(uint32_t(out.leaf_refs.size()), uint32_t(count)));
      out.leaf_refs.insert(out.leaf_refs.end(), node->refs.begin(), node->refs.end());
      out.max_depth = std::max(out.max_depth, depth);
      ++out.leaf_count;
      if (count == 0) ++out.empty_leaf_count;
    } else {
      const size_t first = queue.size();
      if (first + 1 > format::kMaxNodePayload)
        throw std::length_error("kdbuild: too many nodes for the format");
      out.nodes.push_back(format::Node::make_inner(uint32_t(node->axis), node->split, uint32_t(first)));
      queue.emplace_back(node->child[0].get(), depth + 1);
      queue.emplace_back(node->child[1].get(), depth + 1);
    }
  }
  return out;
}

}  // namespace kdt::builder
