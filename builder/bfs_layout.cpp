// The breadth-first layout from depth-first walks: the first counts the nodes and references of
// each depth, which gives every level its offset; the second, in preorder (so each level's nodes
// come left to right, as breadth-first order has them), writes every node and leaf straight to
// its place and frees each subtree once written. Freeing depth-first frees whole runs of memory
// (a subtree's nodes were allocated together), so handing them back to the system as the walk
// goes keeps the tree from adding to the arrays that replace it.
//
// The compacted subtrees under the binned levels are counted and written in parallel: a serial
// preorder walk of the nodes above them gives each subtree, at every depth it spans, the offset
// the serial walk would have reached there, and each subtree then writes from those offsets alone.
#include "builder/bfs_layout.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <memory>
#include <stdexcept>

#include "builder/give_back_memory.h"
#include "builder/large_arrays.h"

namespace kdt::builder {

namespace {

constexpr size_t kLevels = size_t(format::kMaxTreeDepth) + 2;

// Give the freed nodes back every this many nodes (each give-back walks the allocator's lists).
constexpr size_t kGiveBackEvery = size_t(1) << 20;

// A compacted subtree's node I (builder/tmp_tree.h): leaf or not, its count or the index of the
// child above, its first reference or the split.
bool compact_leaf(const CompactSubtree& s, uint32_t i) { return (s.nodes[i].word & 3) == 3; }
uint32_t compact_high(const CompactSubtree& s, uint32_t i) { return s.nodes[i].word >> 2; }

// Per depth from FIRST on, nodes and references; the leaves' tallies.
struct Counts {
  uint32_t first = 0;
  std::vector<size_t> nodes, refs;
  uint32_t max_depth = 0, leaves = 0, empty_leaves = 0;

  void node(uint32_t depth) {
    if (depth + 1 >= kLevels) throw std::length_error("kdbuild: the tree is deeper than the format allows");
    const size_t d = depth - first;
    if (d >= nodes.size()) nodes.resize(d + 1), refs.resize(d + 1);
    ++nodes[d];
  }
  void leaf(uint32_t refs_here, uint32_t depth) {
    if (refs_here > format::kMaxNodePayload)
      throw std::length_error("kdbuild: a leaf or the reference list is too large for the format");
    refs[depth - first] += refs_here;
    max_depth = std::max(max_depth, depth);
    ++leaves;
    if (refs_here == 0) ++empty_leaves;
  }
};

void count_compact(const CompactSubtree& s, uint32_t i, uint32_t depth, Counts& c) {
  c.node(depth);
  if (compact_leaf(s, i)) return c.leaf(compact_high(s, i), depth);
  count_compact(s, i + 1, depth + 1, c);
  count_compact(s, compact_high(s, i), depth + 1, c);
}

// A compacted subtree to lay out: where it hangs, its counts, its offsets per depth.
struct Subtree {
  TmpNode* node;
  uint32_t depth;
  Counts counts;
  std::vector<size_t> next_node, next_ref;  // per depth from depth on
};

// The nodes above the compacted subtrees (all of a tree built without binned levels), counted
// into C, the subtrees listed in preorder.
void count_top(TmpNode& n, uint32_t depth, Counts& c, std::vector<Subtree>& subtrees) {
  if (n.is_compact()) return subtrees.push_back({&n, depth, {}, {}, {}});
  c.node(depth);
  if (n.is_leaf()) return c.leaf(n.ref_count, depth);
  count_top(n.children[0], depth + 1, c, subtrees);
  count_top(n.children[1], depth + 1, c, subtrees);
}

class Placer {
 public:
  // TOTAL: every node and reference, per depth from 0.
  Placer(const Counts& total, LayoutResult& out) : out_(out) {
    size_t nodes = 0, refs = 0;
    for (size_t d = 0; d < total.nodes.size(); ++d) {
      next_node_[d] = nodes;
      next_ref_[d] = refs;
      nodes += total.nodes[d];
      refs += total.refs[d];
    }
    for (size_t d = total.nodes.size(); d < kLevels; ++d) next_node_[d] = nodes, next_ref_[d] = refs;
    if (nodes - 1 > format::kMaxNodePayload) throw std::length_error("kdbuild: too many nodes for the format");
    if (refs > UINT32_MAX) throw std::length_error("kdbuild: a leaf or the reference list is too large for the format");
    // Uninitialised, so that a page counts only once the walk writes it (the walk writes every
    // level as it goes, while it frees the tree); copied into the result's vectors at the end.
    node_count_ = nodes;
    ref_count_ = refs;
    nodes_ = LargeArray<format::Node>(nodes);
    refs_ = LargeArray<uint32_t>(refs);
  }

  // The arrays into OUT (after place()): their copies are made once the tree is gone, a run at a
  // time, each run's pages handed back once copied, so that an array is never held twice.
  void finish() {
    move_out(nodes_.get(), node_count_, out_.nodes);
    nodes_.reset();
    move_out(refs_.get(), ref_count_, out_.leaf_refs);
    refs_.reset();
  }

  // Writes N (at DEPTH) and its subtree, freeing it; the compacted subtrees below only get their
  // offsets (their Subtree, next in SUBTREES from AT), written by place_subtree.
  void place_top(TmpNode& n, uint32_t depth, std::vector<Subtree>& subtrees, size_t& at) {
    if (n.is_compact()) {
      Subtree& s = subtrees[at++];
      for (size_t d = 0; d < s.counts.nodes.size(); ++d) {
        s.next_node.push_back(next_node_[depth + d]);
        s.next_ref.push_back(next_ref_[depth + d]);
        next_node_[depth + d] += s.counts.nodes[d];
        next_ref_[depth + d] += s.counts.refs[d];
      }
      return;
    }
    const size_t index = next_node_[depth]++;
    if (n.is_leaf()) {
      place_leaf(index, n.refs.get(), n.ref_count, next_ref_[depth]);
      n.refs.reset();
    } else {
      nodes_[index] = format::Node::make_inner(uint32_t(n.axis), n.split, uint32_t(next_node_[depth + 1]));
      const size_t subtrees_before = at;
      place_top(n.children[0], depth + 1, subtrees, at);
      place_top(n.children[1], depth + 1, subtrees, at);
      if (at == subtrees_before) n.children.reset();  // else freed with the tree, once they are written
    }
    gave(1);
  }

  // Writes compacted subtree S from its own offsets and frees it (any thread).
  void place_subtree(Subtree& s) {
    place_compact(*s.node->compact, 0, 0, s);
    gave(s.node->compact->nodes.size());
    s.node->compact.reset();
  }

 private:
  template <class T>
  static void move_out(const T* from, size_t n, std::vector<T>& to) {
    constexpr size_t kRun = (size_t(1) << 24) / sizeof(T);  // 16 MiB
    to.clear();
    to.reserve(n);
    for (size_t i = 0; i < n; i += kRun) {
      const size_t end = std::min(n, i + kRun);
      to.insert(to.end(), from + i, from + end);
      give_back_pages(from + i, (end - i) * sizeof(T));
    }
  }

  void place_leaf(size_t index, const uint32_t* refs, uint32_t count, size_t& next_ref) {
    const size_t first = next_ref;
    next_ref += count;
    if (count > 0) std::copy(refs, refs + count, refs_.get() + first);
    nodes_[index] = format::Node::make_leaf(uint32_t(first), count);
  }

  // Node I of S at depth S.depth + D.
  void place_compact(const CompactSubtree& c, uint32_t i, uint32_t d, Subtree& s) {
    const size_t index = s.next_node[d]++;
    if (compact_leaf(c, i)) {
      place_leaf(index, c.refs.data() + c.nodes[i].payload, compact_high(c, i), s.next_ref[d]);
    } else {
      const float split = std::bit_cast<float>(c.nodes[i].payload);
      nodes_[index] = format::Node::make_inner(c.nodes[i].word & 3, split, uint32_t(s.next_node[d + 1]));
      place_compact(c, i + 1, d + 1, s);
      place_compact(c, compact_high(c, i), d + 1, s);
    }
  }

  void gave(size_t nodes) {
    const size_t before = placed_.fetch_add(nodes);
    if (before / kGiveBackEvery != (before + nodes) / kGiveBackEvery) give_back_free_memory();
  }

  LayoutResult& out_;
  size_t node_count_ = 0, ref_count_ = 0;
  LargeArray<format::Node> nodes_;
  LargeArray<uint32_t> refs_;
  std::array<size_t, kLevels> next_node_{}, next_ref_{};
  std::atomic<size_t> placed_{0};
};

}  // namespace

LayoutResult bfs_layout(std::unique_ptr<TmpNode> root) {
  LayoutResult out;
  Counts total;
  std::vector<Subtree> subtrees;
  count_top(*root, 0, total, subtrees);
  tbb::parallel_for(size_t(0), subtrees.size(), [&](size_t j) {
    Subtree& s = subtrees[j];
    s.counts.first = s.depth;
    count_compact(*s.node->compact, 0, s.depth, s.counts);
  });
  for (const Subtree& s : subtrees) {  // the sum, in order
    for (size_t d = 0; d < s.counts.nodes.size(); ++d) {
      const uint32_t depth = s.depth + uint32_t(d);
      if (depth >= total.nodes.size()) total.nodes.resize(depth + 1), total.refs.resize(depth + 1);
      total.nodes[depth] += s.counts.nodes[d];
      total.refs[depth] += s.counts.refs[d];
    }
    total.max_depth = std::max(total.max_depth, s.counts.max_depth);
    total.leaves += s.counts.leaves;
    total.empty_leaves += s.counts.empty_leaves;
  }
  out.max_depth = total.max_depth;
  out.leaf_count = total.leaves;
  out.empty_leaf_count = total.empty_leaves;
  Placer placer(total, out);
  size_t at = 0;
  placer.place_top(*root, 0, subtrees, at);
  // One subtree a task: the subtrees are many, each small beside the tree.
  tbb::parallel_for(size_t(0), subtrees.size(), [&](size_t j) { placer.place_subtree(subtrees[j]); });
  root.reset();
  give_back_free_memory();
  placer.finish();
  return out;
}

}  // namespace kdt::builder
