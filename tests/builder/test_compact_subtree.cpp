// Compacted subtrees (builder/tmp_tree.h; the sweep builds its sequential subtrees straight into
// them) lay out exactly as the TmpNodes they stand for: random trees laid out as they are and
// with random subtrees compacted (the root too) give the same node and reference arrays and the
// same counts.
#include <catch2/catch.hpp>

#include <bit>
#include <memory>
#include <random>

#include "builder/bfs_layout.h"
#include "builder/tmp_tree.h"

namespace {

using kdt::builder::TmpNode;

// The preorder of N's subtree appended to C (as the sweep writes it), N's nodes freed.
void emit(TmpNode& n, kdt::builder::CompactSubtree& c) {
  const size_t index = c.nodes.size();
  c.nodes.push_back({});
  if (n.is_leaf()) {
    c.nodes[index] = {kdt::builder::compact_word(3, n.ref_count), uint32_t(c.refs.size())};
    c.refs.insert(c.refs.end(), n.refs.get(), n.refs.get() + n.ref_count);
    return;
  }
  emit(n.children[0], c);
  const size_t above = c.nodes.size();
  emit(n.children[1], c);
  c.nodes[index] = {kdt::builder::compact_word(uint32_t(n.axis), above), std::bit_cast<uint32_t>(n.split)};
}

void compact_subtree(TmpNode& subtree, TmpNode& out) {
  auto c = std::make_unique<kdt::builder::CompactSubtree>();
  emit(subtree, *c);
  out = TmpNode{};
  out.axis = 4;
  out.compact = std::move(c);
}

// Two copies of one random tree: at most DEPTH levels, leaves with 0-4 references.
void grow(std::mt19937& rng, int depth, TmpNode& a, TmpNode& b) {
  if (depth == 0 || rng() % 4 == 0) {
    const uint32_t count = uint32_t(rng() % 5);
    a.ref_count = b.ref_count = count;
    if (count) {
      a.refs = std::make_unique<uint32_t[]>(count);
      b.refs = std::make_unique<uint32_t[]>(count);
      for (uint32_t i = 0; i < count; ++i) a.refs[i] = b.refs[i] = uint32_t(rng() % 1000);
    }
    return;
  }
  a.axis = b.axis = int(rng() % 3);
  a.split = b.split = float(rng() % 2000) / 7.0f - 100.0f;
  a.children = std::make_unique<TmpNode[]>(2);
  b.children = std::make_unique<TmpNode[]>(2);
  grow(rng, depth - 1, a.children[0], b.children[0]);
  grow(rng, depth - 1, a.children[1], b.children[1]);
}

// Compacts random subtrees of N in place (each node with probability 1 in 3).
void compact_some(std::mt19937& rng, TmpNode& n) {
  if (rng() % 3 == 0) {
    TmpNode moved = std::move(n);
    compact_subtree(moved, n);
    return;
  }
  if (n.is_leaf()) return;
  compact_some(rng, n.children[0]);
  compact_some(rng, n.children[1]);
}

}  // namespace

TEST_CASE("compacted subtrees lay out as the TmpNodes they replace", "[builder][layout]") {
  for (uint32_t seed = 1; seed <= 60; ++seed) {
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    auto plain = std::make_unique<TmpNode>(), compacted = std::make_unique<TmpNode>();
    grow(rng, 3 + int(seed % 10), *plain, *compacted);
    if (seed % 5 == 0) {
      TmpNode moved = std::move(*compacted);
      compact_subtree(moved, *compacted);  // the whole tree
    } else {
      compact_some(rng, *compacted);
    }
    const kdt::builder::LayoutResult a = kdt::builder::bfs_layout(std::move(plain));
    const kdt::builder::LayoutResult b = kdt::builder::bfs_layout(std::move(compacted));
    REQUIRE(a.nodes.size() == b.nodes.size());
    bool same_nodes = true;
    for (size_t i = 0; i < a.nodes.size(); ++i)
      same_nodes = same_nodes && a.nodes[i].bits == b.nodes[i].bits && a.nodes[i].first_ref == b.nodes[i].first_ref;
    CHECK(same_nodes);
    CHECK(a.leaf_refs == b.leaf_refs);
    CHECK(a.max_depth == b.max_depth);
    CHECK(a.leaf_count == b.leaf_count);
    CHECK(a.empty_leaf_count == b.empty_leaf_count);
  }
}
