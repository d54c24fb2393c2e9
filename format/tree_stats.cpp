// Tree statistics by a walk from the scene box, carrying each node's box and depth; its lower
// subtrees walked in parallel.
#include "format/tree_stats.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace kdt::format {
namespace {

struct Box {
  double lo[3], hi[3];
  double area() const {
    const double d[3] = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
    return 2.0 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0]);
  }
};

struct Item {
  uint32_t node;
  uint32_t depth;
  Box box;
};

constexpr size_t kHistogramBins = 17;  // 0..15 and "16 or more"

// Subtrees rooted at this depth are walked in parallel, each into sums of its own, and the sums
// added in depth-first order: the order of every floating-point sum is the tree's, whatever the
// threads (the SAH cost stored in a file is the same with any thread count).
constexpr uint32_t kSubtreeDepth = 12;

// The sums of a walk, in the order it visits the nodes.
struct Sums {
  uint32_t inner_nodes = 0, leaves = 0, empty_leaves = 0, max_depth = 0, largest_leaf = 0;
  uint64_t references = 0;
  std::array<uint64_t, kHistogramBins> histogram{};
  double depth_sum = 0, expected_traversals = 0, expected_intersections = 0;

  void add(const Sums& o) {
    inner_nodes += o.inner_nodes, leaves += o.leaves, empty_leaves += o.empty_leaves;
    max_depth = std::max(max_depth, o.max_depth), largest_leaf = std::max(largest_leaf, o.largest_leaf);
    references += o.references;
    for (size_t b = 0; b < kHistogramBins; ++b) histogram[b] += o.histogram[b];
    depth_sum += o.depth_sum, expected_traversals += o.expected_traversals;
    expected_intersections += o.expected_intersections;
  }
};

class Walk {
 public:
  Walk(const TreeView& tree, double root_area) : tree_(tree), root_area_(root_area) {}

  // Walks the subtree of ROOT depth first into S; with STOP_AT, the inner nodes at that depth are
  // not entered but listed in ROOTS, in the walk's order.
  void run(const Item& root, Sums& s, uint32_t stop_at = UINT32_MAX, std::vector<Item>* roots = nullptr) const {
    std::vector<Item> stack{root};
    while (!stack.empty()) {
      const Item it = stack.back();
      stack.pop_back();
      const Node& node = tree_.nodes[it.node];
      if (!node.is_leaf() && it.depth == stop_at) {
        roots->push_back(it);
        continue;
      }
      const double p = relative(it.box);
      if (node.is_leaf()) {
        const uint32_t count = node.ref_count();
        ++s.leaves;
        if (count == 0) ++s.empty_leaves;
        s.references += count;
        s.largest_leaf = std::max(s.largest_leaf, count);
        ++s.histogram[std::min<size_t>(count, kHistogramBins - 1)];
        s.max_depth = std::max(s.max_depth, it.depth);
        s.depth_sum += it.depth;
        s.expected_intersections += p * count;
        continue;
      }
      ++s.inner_nodes;
      s.expected_traversals += p;
      const uint32_t axis = node.axis();
      // A split outside its node's box leaves one child empty of space: clamp for the areas.
      const double split = std::clamp(double(node.split), it.box.lo[axis], it.box.hi[axis]);
      Item below{node.first_child(), it.depth + 1, it.box};
      Item above{node.first_child() + 1, it.depth + 1, it.box};
      below.box.hi[axis] = split;
      above.box.lo[axis] = split;
      stack.push_back(above);
      stack.push_back(below);
    }
  }

 private:
  // A box without area (a point or a segment) is hit by no ray: count every node as visited.
  double relative(const Box& b) const { return root_area_ > 0 ? b.area() / root_area_ : 1.0; }

  const TreeView& tree_;
  double root_area_;
};

}  // namespace

TreeStats compute_stats(const TreeView& tree, float traversal_cost, float intersection_cost) {
  TreeStats s;
  s.leaf_size_histogram.assign(kHistogramBins, 0);
  s.nodes = uint32_t(tree.nodes.size());
  if (tree.nodes.empty() || !tree.scene) return s;

  Box root;
  for (int k = 0; k < 3; ++k) {
    root.lo[k] = tree.scene->bounds_min[k];
    root.hi[k] = tree.scene->bounds_max[k];
  }
  const Walk walk(tree, root.area());
  Sums sums;
  std::vector<Item> roots;
  walk.run({0, 0, root}, sums, kSubtreeDepth, &roots);
  std::vector<Sums> parts(roots.size());
  tbb::parallel_for(size_t(0), roots.size(), [&](size_t j) { walk.run(roots[j], parts[j]); });
  for (const Sums& part : parts) sums.add(part);

  s.inner_nodes = sums.inner_nodes, s.leaves = sums.leaves, s.empty_leaves = sums.empty_leaves;
  s.max_depth = sums.max_depth, s.largest_leaf = sums.largest_leaf, s.references = sums.references;
  std::copy(sums.histogram.begin(), sums.histogram.end(), s.leaf_size_histogram.begin());
  s.expected_traversals = sums.expected_traversals, s.expected_intersections = sums.expected_intersections;
  s.mean_leaf_depth = s.leaves ? sums.depth_sum / s.leaves : 0.0;
  const uint64_t records = tree.record_count();
  s.references_per_triangle = records == 0 ? 0.0 : double(s.references) / double(records);
  s.sah_cost = traversal_cost * s.expected_traversals + intersection_cost * s.expected_intersections;
  return s;
}

}  // namespace kdt::format
