#include "builder/bfs_layout.h"

#include <algorithm>
#include <deque>
#include <stdexcept>
#include <utility>

#include "builder/give_back_memory.h"

namespace kdt::builder {

namespace {

// Nodes and references of the tree under NODE, for reserving the arrays once (no doubling).
void count(const TmpNode& node, size_t& nodes, size_t& refs) {
  const TmpNode* n = &node;
  std::vector<const TmpNode*> todo;
  for (;;) {
    ++nodes;
    if (n->is_leaf()) {
      refs += n->ref_count;
      if (todo.empty()) return;
      n = todo.back();
      todo.pop_back();
    } else {
      todo.push_back(&n->children[1]);
      n = &n->children[0];
    }
  }
}

// Give the freed nodes back to the system every this many nodes, so that the arrays being filled
// take the place of the tree being freed instead of adding to it.
constexpr size_t kGiveBackEvery = size_t(1) << 20;

}  // namespace

LayoutResult bfs_layout(std::unique_ptr<TmpNode> root) {
  LayoutResult out;
  size_t node_total = 0, ref_total = 0;
  count(*root, node_total, ref_total);
  out.nodes.reserve(node_total);
  out.leaf_refs.reserve(ref_total);
  // The queue is the output order: the front is node out.nodes.size(), with its depth. Each node
  // is freed once laid out (a pair of children once both are queued), so the queue holds the
  // tree's frontier and not the tree.
  std::deque<std::pair<TmpNode, uint32_t>> queue;
  queue.emplace_back(std::move(*root), 0);
  root.reset();
  size_t next_index = 1;  // the index the next queued node gets
  while (!queue.empty()) {
    TmpNode node = std::move(queue.front().first);
    const uint32_t depth = queue.front().second;
    queue.pop_front();
    if (node.is_leaf()) {
      const size_t count = node.ref_count;
      if (count > format::kMaxNodePayload || out.leaf_refs.size() > UINT32_MAX - count)
        throw std::length_error("kdbuild: a leaf or the reference list is too large for the format");
      out.nodes.push_back(format::Node::make_leaf(uint32_t(out.leaf_refs.size()), uint32_t(count)));
      out.leaf_refs.insert(out.leaf_refs.end(), node.refs.get(), node.refs.get() + count);
      out.max_depth = std::max(out.max_depth, depth);
      ++out.leaf_count;
      if (count == 0) ++out.empty_leaf_count;
    } else {
      const size_t first = next_index;
      if (first + 1 > format::kMaxNodePayload)
        throw std::length_error("kdbuild: too many nodes for the format");
      out.nodes.push_back(format::Node::make_inner(uint32_t(node.axis), node.split, uint32_t(first)));
      queue.emplace_back(std::move(node.children[0]), depth + 1);
      queue.emplace_back(std::move(node.children[1]), depth + 1);
      next_index += 2;
    }
    if (out.nodes.size() % kGiveBackEvery == 0) give_back_free_memory();
  }
  give_back_free_memory();
  return out;
}

}  // namespace kdt::builder
