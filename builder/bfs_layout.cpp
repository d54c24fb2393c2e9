// The breadth-first layout from two depth-first walks: the first counts the nodes and references
// of each depth, which gives every level its offset; the second, in preorder (so each level's
// nodes come left to right, as breadth-first order has them), writes every node and leaf straight
// to its place and frees each subtree once written. Freeing depth-first frees whole runs of
// memory (a subtree's nodes were allocated together), so handing them back to the system as the
// walk goes keeps the tree from adding to the arrays that replace it.
#include "builder/bfs_layout.h"

#include <algorithm>
#include <array>
#include <bit>
#include <memory>
#include <stdexcept>

#include "builder/give_back_memory.h"

namespace kdt::builder {

namespace {

constexpr size_t kLevels = size_t(format::kMaxTreeDepth) + 2;

// Give the freed nodes back every this many nodes (each give-back walks the allocator's lists).
constexpr size_t kGiveBackEvery = size_t(1) << 20;

struct LevelCounts {
  std::array<size_t, kLevels> nodes{}, refs{};
};

// A compacted subtree's node I (builder/tmp_tree.h): leaf or not, its count or the index of the
// child above, its first reference or the split.
bool compact_leaf(const CompactSubtree& s, uint32_t i) { return (s.nodes[i].word & 3) == 3; }
uint32_t compact_high(const CompactSubtree& s, uint32_t i) { return s.nodes[i].word >> 2; }

void count_leaf(uint32_t refs, uint32_t depth, LevelCounts& c, LayoutResult& out) {
  if (refs > format::kMaxNodePayload)
    throw std::length_error("kdbuild: a leaf or the reference list is too large for the format");
  c.refs[depth] += refs;
  out.max_depth = std::max(out.max_depth, depth);
  ++out.leaf_count;
  if (refs == 0) ++out.empty_leaf_count;
}

void check_depth(uint32_t depth) {
  if (depth + 1 >= kLevels) throw std::length_error("kdbuild: the tree is deeper than the format allows");
}

void count_compact(const CompactSubtree& s, uint32_t i, uint32_t depth, LevelCounts& c, LayoutResult& out) {
  check_depth(depth);
  ++c.nodes[depth];
  if (compact_leaf(s, i)) return count_leaf(compact_high(s, i), depth, c, out);
  count_compact(s, i + 1, depth + 1, c, out);
  count_compact(s, compact_high(s, i), depth + 1, c, out);
}

void count(const TmpNode& n, uint32_t depth, LevelCounts& c, LayoutResult& out) {
  if (n.is_compact()) return count_compact(*n.compact, 0, depth, c, out);
  check_depth(depth);
  ++c.nodes[depth];
  if (n.is_leaf()) return count_leaf(n.ref_count, depth, c, out);
  count(n.children[0], depth + 1, c, out);
  count(n.children[1], depth + 1, c, out);
}

template <class T>
void move_out(const T* from, size_t n, std::vector<T>& to) {
  constexpr size_t kRun = (size_t(1) << 24) / sizeof(T);  // 16 MiB
  to.clear();
  to.reserve(n);
  for (size_t i = 0; i < n; i += kRun) {
    const size_t end = std::min(n, i + kRun);
    to.insert(to.end(), from + i, from + end);
    give_back_pages(from + i, (end - i) * sizeof(T));
  }
}

class Placer {
 public:
  Placer(const LevelCounts& c, LayoutResult& out) : out_(out) {
    size_t nodes = 0, refs = 0;
    for (size_t d = 0; d < kLevels; ++d) {
      next_node_[d] = nodes;
      next_ref_[d] = refs;
      nodes += c.nodes[d];
      refs += c.refs[d];
    }
    if (nodes - 1 > format::kMaxNodePayload) throw std::length_error("kdbuild: too many nodes for the format");
    if (refs > UINT32_MAX) throw std::length_error("kdbuild: a leaf or the reference list is too large for the format");
    // Uninitialised, so that a page counts only once the walk writes it (the walk writes every
    // level as it goes, while it frees the tree); copied into the result's vectors at the end.
    node_count_ = nodes;
    ref_count_ = refs;
    nodes_ = std::make_unique_for_overwrite<format::Node[]>(nodes);
    refs_ = std::make_unique_for_overwrite<uint32_t[]>(refs);
  }

  // The arrays into OUT (after place()): their copies are made once the tree is gone, a run at a
  // time, each run's pages handed back once copied, so that an array is never held twice.
  void finish() {
    move_out(nodes_.get(), node_count_, out_.nodes);
    nodes_.reset();
    move_out(refs_.get(), ref_count_, out_.leaf_refs);
    refs_.reset();
  }

  // Writes N (at DEPTH) and its subtree, freeing the subtree's memory.
  void place(TmpNode& n, uint32_t depth) {
    if (n.is_compact()) {
      place_compact(*n.compact, 0, depth);
      n.compact.reset();
      return;
    }
    const size_t index = next_node_[depth]++;
    if (n.is_leaf()) {
      place_leaf(index, n.refs.get(), n.ref_count, depth);
      n.refs.reset();
    } else {
      nodes_[index] = format::Node::make_inner(uint32_t(n.axis), n.split, uint32_t(next_node_[depth + 1]));
      place(n.children[0], depth + 1);
      place(n.children[1], depth + 1);
      n.children.reset();
    }
    if (++placed_ % kGiveBackEvery == 0) give_back_free_memory();
  }

 private:
  void place_leaf(size_t index, const uint32_t* refs, uint32_t count, uint32_t depth) {
    const size_t first = next_ref_[depth];
    next_ref_[depth] += count;
    if (count > 0) std::copy(refs, refs + count, refs_.get() + first);
    nodes_[index] = format::Node::make_leaf(uint32_t(first), count);
  }

  void place_compact(const CompactSubtree& s, uint32_t i, uint32_t depth) {
    const size_t index = next_node_[depth]++;
    if (compact_leaf(s, i)) {
      place_leaf(index, s.refs.data() + s.nodes[i].payload, compact_high(s, i), depth);
    } else {
      const float split = std::bit_cast<float>(s.nodes[i].payload);
      nodes_[index] = format::Node::make_inner(s.nodes[i].word & 3, split, uint32_t(next_node_[depth + 1]));
      place_compact(s, i + 1, depth + 1);
      place_compact(s, compact_high(s, i), depth + 1);
    }
    if (++placed_ % kGiveBackEvery == 0) give_back_free_memory();
  }

  LayoutResult& out_;
  size_t node_count_ = 0, ref_count_ = 0;
  std::unique_ptr<format::Node[]> nodes_;
  std::unique_ptr<uint32_t[]> refs_;
  std::array<size_t, kLevels> next_node_{}, next_ref_{};
  size_t placed_ = 0;
};

}  // namespace

LayoutResult bfs_layout(std::unique_ptr<TmpNode> root) {
  LayoutResult out;
  LevelCounts counts;
  count(*root, 0, counts, out);
  Placer placer(counts, out);
  placer.place(*root, 0);
  root.reset();
  give_back_free_memory();
  placer.finish();
  return out;
}

}  // namespace kdt::builder
