#include "builder/parts_build.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <stdexcept>
#include <vector>

namespace kdt::builder {
namespace {

constexpr size_t kBlock = size_t(1) << 16;  // triangles a task walks (and a collection block)

struct TopNode {
  Box3f box;
  int depth = 0;
  double weight = 1.0;  // its share of the progress
  TmpNode* out = nullptr;
  int axis = -1;        // split on this axis at POS, its children at CHILD and CHILD + 1; -1: a leaf
  float pos = 0;
  uint32_t child = 0;
  uint64_t count = 0;   // references, once a pass has counted them
  int slot = -1;        // during a pass: where its counts (or its part's references) go; -1: none
};

class TopLevels {
 public:
  TopLevels(const MeshTriangles& tris, const Box3f& root_box, TmpNode& out) : tris_(tris) {
    nodes_.push_back({root_box, 0, 1.0, &out});
  }
  std::vector<TopNode>& nodes() { return nodes_; }

  // Calls VISIT(leaf, bounds) for every leaf of the levels so far that triangle T reaches, with
  // its bounds clipped to that leaf as the binned levels would have them there.
  template <class Visit>
  void walk(uint32_t t, const Visit& visit) const {
    const Triangle tri = tris_[t];
    Box3f b;
    if (!clip_bounds(tri[0], tri[1], tri[2], nodes_[0].box, b))
      throw std::logic_error("build_in_parts: a triangle lies outside the root box");
    walk_from(0, tri, b, visit);
  }

  // Splits leaf I at PLANE: two new leaves, and the node in the tree.
  void split(uint32_t i, const BinnedPlane& plane) {
    const uint32_t child = uint32_t(nodes_.size());
    TmpNode* kids = make_inner(*nodes_[i].out, plane.axis, plane.pos);
    TopNode below{nodes_[i].box, nodes_[i].depth + 1, 0.0, &kids[0]}, above = below;
    above.out = &kids[1];
    below.box.hi[plane.axis] = plane.pos;
    above.box.lo[plane.axis] = plane.pos;
    nodes_[i].axis = plane.axis, nodes_[i].pos = plane.pos, nodes_[i].child = child;
    nodes_.push_back(below);
    nodes_.push_back(above);
  }

 private:
  template <class Visit>
  void walk_from(uint32_t i, const Triangle& tri, const Box3f& b, const Visit& visit) const {
    const TopNode& n = nodes_[i];
    if (n.axis < 0) return visit(i, b);
    switch (side_of(b, n.axis, n.pos)) {
      case kBelow: return walk_from(n.child, tri, b, visit);
      case kAbove: return walk_from(n.child + 1, tri, b, visit);
      case kStraddles: break;
    }
    Box3f pieces[2];
    const unsigned children =
        straddler_pieces(tri[0], tri[1], tri[2], nodes_[n.child].box, nodes_[n.child + 1].box, n.axis, n.pos, pieces);
    for (unsigned c = 0; c < 2; ++c)
      if (children & (1u << c)) walk_from(n.child + c, tri, pieces[c], visit);
  }

  const MeshTriangles& tris_;
  std::vector<TopNode> nodes_;
};

// One pass: the bin counts of the leaves OPEN (their slots set), summed in slot order.
std::vector<BinCounts> count_pass(const MeshTriangles& tris, TopLevels& top, const std::vector<uint32_t>& open) {
  std::vector<TopNode>& nodes = top.nodes();
  std::vector<BinFrame> frames;
  for (size_t j = 0; j < open.size(); ++j) {
    nodes[open[j]].slot = int(j);
    frames.emplace_back(nodes[open[j]].box);
  }
  tbb::enumerable_thread_specific<std::vector<BinCounts>> per_thread(
      [&] { return std::vector<BinCounts>(open.size()); });
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tris.size(), kBlock), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<BinCounts>& counts = per_thread.local();
    for (size_t t = r.begin(); t < r.end(); ++t)
      top.walk(uint32_t(t), [&](uint32_t i, const Box3f& b) {
        if (nodes[i].slot >= 0) counts[size_t(nodes[i].slot)].add(frames[size_t(nodes[i].slot)], b);
      });
  });
  std::vector<BinCounts> sums(open.size());
  for (const auto& counts : per_thread)
    for (size_t j = 0; j < open.size(); ++j) sums[j].add(counts[j]);
  for (uint32_t i : open) nodes[i].slot = -1;
  return sums;
}

// Two passes: the references of the leaves GROUP (ascending, with their clipped bounds), the
// first counting them per block of triangles so that the second writes each straight to its place.
std::vector<BinnedWork> collect_pass(const MeshTriangles& tris, TopLevels& top, const std::vector<uint32_t>& group) {
  std::vector<TopNode>& nodes = top.nodes();
  const size_t g = group.size(), blocks = (tris.size() + kBlock - 1) / kBlock;
  for (size_t j = 0; j < g; ++j) nodes[group[j]].slot = int(j);
  std::vector<uint64_t> at(blocks * g);  // per block and part: its count, then its first slot
  const auto each_block = [&](const auto& body) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t block = r.begin(); block < r.end(); ++block) body(block);
    });
  };
  each_block([&](size_t block) {
    uint64_t* count = &at[block * g];
    for (size_t t = block * kBlock; t < std::min(tris.size(), (block + 1) * kBlock); ++t)
      top.walk(uint32_t(t), [&](uint32_t i, const Box3f&) {
        if (nodes[i].slot >= 0) ++count[nodes[i].slot];
      });
  });
  std::vector<BinnedWork> works(g);
  for (size_t j = 0; j < g; ++j) {
    uint64_t next = 0;
    for (size_t block = 0; block < blocks; ++block) {
      const uint64_t c = at[block * g + j];
      at[block * g + j] = next;
      next += c;
    }
    if (next != nodes[group[j]].count) throw std::logic_error("build_in_parts: a part's count changed between passes");
    works[j].box = nodes[group[j]].box;
    works[j].ids.resize(next);
    works[j].bounds.resize(next);
  }
  each_block([&](size_t block) {
    uint64_t* next = &at[block * g];
    for (size_t t = block * kBlock; t < std::min(tris.size(), (block + 1) * kBlock); ++t)
      top.walk(uint32_t(t), [&](uint32_t i, const Box3f& b) {
        if (nodes[i].slot < 0) return;
        BinnedWork& w = works[size_t(nodes[i].slot)];
        const uint64_t k = next[nodes[i].slot]++;
        w.ids[k] = uint32_t(t);
        w.bounds[k] = b;
      });
  });
  for (uint32_t i : group) nodes[i].slot = -1;
  return works;
}

}  // namespace

PartsReport build_in_parts(const MeshTriangles& tris, const Box3f& root_box, const SweepParams& params,
                           TmpNode& out, const ExactSubtree& exact) {
  PartsReport report;
  TopLevels top(tris, root_box, out);
  std::vector<TopNode>& nodes = top.nodes();
  // Level by level: count the open leaves, then split those above part_refs as build_binned
  // would split them (the same counts give the same plane), the rest become parts.
  std::vector<uint32_t> open = {0}, parts;
  while (!open.empty()) {
    const std::vector<BinCounts> counts = count_pass(tris, top, open);
    ++report.passes;
    for (size_t j = 0; j < open.size(); ++j) nodes[open[j]].count = counts[j].count;
    // The children's shares of the progress, as build_binned gives them (open holds them in pairs).
    for (size_t j = 0; open[0] != 0 && j < open.size(); j += 2) {
      const uint32_t below = open[j];
      const double parent_weight = nodes[below].weight;  // the pair carries its parent's weight
      nodes[below].weight = share_below(parent_weight, nodes[below].count, nodes[below + 1].count);
      nodes[below + 1].weight = parent_weight - nodes[below].weight;
    }
    std::vector<uint32_t> next;
    for (size_t j = 0; j < open.size(); ++j) {
      const uint32_t i = open[j];
      const uint64_t n = nodes[i].count;
      BinnedPlane best;
      if (n > params.part_refs && binned_split_tried(n, nodes[i].depth, params))
        best = cheapest_boundary(nodes[i].box, uint32_t(n), counts[j], params.cost);
      if (n > params.part_refs && binned_split_taken(best, n, params)) {
        const double weight = nodes[i].weight;
        top.split(i, best);
        const uint32_t child = nodes[i].child;
        nodes[child].weight = nodes[child + 1].weight = weight;  // divided once they are counted
        next.push_back(child);
        next.push_back(child + 1);
      } else {
        parts.push_back(i);
      }
    }
    open = std::move(next);
  }

  // Parts in groups of at most part_refs references (a larger part alone), in the order found.
  report.parts = uint32_t(parts.size());
  for (size_t first = 0; first < parts.size();) {
    std::vector<uint32_t> group;
    uint64_t held = 0;
    while (first < parts.size() && (group.empty() || held + nodes[parts[first]].count <= params.part_refs)) {
      held += nodes[parts[first]].count;
      report.largest_part = std::max(report.largest_part, nodes[parts[first]].count);
      group.push_back(parts[first++]);
    }
    std::vector<BinnedWork> works = collect_pass(tris, top, group);
    report.passes += 2;
    ++report.groups;
    tbb::parallel_for(size_t(0), group.size(), [&](size_t j) {
      const TopNode& n = nodes[group[j]];
      build_node(tris, params, works[j], n.depth, n.weight, *n.out, exact);
    });
  }
  return report;
}

}  // namespace kdt::builder
