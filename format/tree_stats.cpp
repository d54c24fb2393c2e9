// Tree statistics by one walk from the scene box, carrying each node's box and depth.
#include "format/tree_stats.h"

#include <algorithm>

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
  const double root_area = root.area();
  // A box without area (a point or a segment) is hit by no ray: count every node as visited.
  auto relative = [&](const Box& b) { return root_area > 0 ? b.area() / root_area : 1.0; };

  double depth_sum = 0;
  std::vector<Item> stack{{0, 0, root}};
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    const Node& node = tree.nodes[it.node];
    const double p = relative(it.box);
    if (node.is_leaf()) {
      const uint32_t count = node.ref_count();
      ++s.leaves;
      if (count == 0) ++s.empty_leaves;
      s.references += count;
      s.largest_leaf = std::max(s.largest_leaf, count);
      ++s.leaf_size_histogram[std::min<size_t>(count, kHistogramBins - 1)];
      s.max_depth = std::max(s.max_depth, it.depth);
      depth_sum += it.depth;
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
  s.mean_leaf_depth = s.leaves ? depth_sum / s.leaves : 0.0;
  const uint64_t records = tree.record_count();
  s.references_per_triangle = records == 0 ? 0.0 : double(s.references) / double(records);
  s.sah_cost = traversal_cost * s.expected_traversals + intersection_cost * s.expected_intersections;
  return s;
}

}  // namespace kdt::format
