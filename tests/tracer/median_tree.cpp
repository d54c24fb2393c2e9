#include "median_tree.h"

#include <algorithm>
#include <deque>
#include <memory>

#include "builder/plucker_records.h"

namespace kdt::test {
namespace {

struct Box {
  float lo[3], hi[3];
};

struct TmpNode {
  bool leaf = true;
  uint32_t axis = 0;
  float split = 0;
  std::unique_ptr<TmpNode> below, above;
  std::vector<uint32_t> tris;
  uint32_t depth = 0;
};

Box triangle_box(const builder::TriangleSoup& s, uint32_t t) {
  Box b;
  for (int k = 0; k < 3; ++k) {
    b.lo[k] = b.hi[k] = s.vertices[s.triangles[t][0]][k];
    for (int j = 1; j < 3; ++j) {
      b.lo[k] = std::min(b.lo[k], s.vertices[s.triangles[t][j]][k]);
      b.hi[k] = std::max(b.hi[k], s.vertices[s.triangles[t][j]][k]);
    }
  }
  return b;
}

void split_node(TmpNode& n, const Box& box, const std::vector<Box>& boxes, const MedianTreeOptions& opt) {
  if (n.tris.size() <= opt.max_leaf || n.depth >= opt.max_depth) return;
  uint32_t axis = 0;
  for (uint32_t k = 1; k < 3; ++k) {
    if (box.hi[k] - box.lo[k] > box.hi[axis] - box.lo[axis]) axis = k;
  }
  std::vector<float> mins;
  for (uint32_t t : n.tris) mins.push_back(boxes[t].lo[axis]);
  std::nth_element(mins.begin(), mins.begin() + long(mins.size() / 2), mins.end());
  float split = mins[mins.size() / 2];
  if (!(split > box.lo[axis] && split < box.hi[axis])) split = 0.5f * (box.lo[axis] + box.hi[axis]);
  if (!(split > box.lo[axis] && split < box.hi[axis])) return;
  auto below = std::make_unique<TmpNode>(), above = std::make_unique<TmpNode>();
  for (uint32_t t : n.tris) {
    if (boxes[t].lo[axis] <= split) below->tris.push_back(t);
    if (boxes[t].hi[axis] >= split) above->tris.push_back(t);
  }
  // Stop where a split makes no progress or mostly duplicates references (small test trees).
  const size_t count = n.tris.size();
  if (below->tris.size() == count || above->tris.size() == count) return;
  if (below->tris.size() + above->tris.size() > count + count / 2 + 1) return;
  n.leaf = false;
  n.axis = axis;
  n.split = split;
  n.tris.clear();
  below->depth = above->depth = n.depth + 1;
  Box bb = box, ab = box;
  bb.hi[axis] = split;
  ab.lo[axis] = split;
  split_node(*below, bb, boxes, opt);
  split_node(*above, ab, boxes, opt);
  n.below = std::move(below);
  n.above = std::move(above);
}

format::TreeData layout(const builder::TriangleSoup& soup, const TmpNode& root, const Box& box) {
  format::TreeData data;
  auto& s = data.scene;
  for (int k = 0; k < 3; ++k) {
    s.bounds_min[k] = box.lo[k];
    s.bounds_max[k] = box.hi[k];
    s.frame_origin[k] = 0.5f * (box.lo[k] + box.hi[k]);
  }
  const std::array<float, 3> origin{s.frame_origin[0], s.frame_origin[1], s.frame_origin[2]};
  for (const auto& t : soup.triangles) {
    data.triangles.push_back(builder::make_record(soup.vertices[t[0]], soup.vertices[t[1]], soup.vertices[t[2]], origin));
  }
  // Breadth-first: a node's children get the next two free slots when it is dequeued.
  std::deque<const TmpNode*> queue{&root};
  data.nodes.push_back({});
  uint32_t index = 0;
  while (!queue.empty()) {
    const TmpNode* n = queue.front();
    queue.pop_front();
    if (n->leaf) {
      data.nodes[index] = format::Node::make_leaf(uint32_t(data.leaf_refs.size()), uint32_t(n->tris.size()));
      data.leaf_refs.insert(data.leaf_refs.end(), n->tris.begin(), n->tris.end());
      s.max_depth = std::max(s.max_depth, n->depth);
    } else {
      data.nodes[index] = format::Node::make_inner(n->axis, n->split, uint32_t(data.nodes.size()));
      data.nodes.push_back({});
      data.nodes.push_back({});
      queue.push_back(n->below.get());
      queue.push_back(n->above.get());
    }
    ++index;
  }
  s.node_count = uint32_t(data.nodes.size());
  s.ref_count = uint32_t(data.leaf_refs.size());
  s.triangle_count = uint32_t(data.triangles.size());
  s.mesh_face_count = uint32_t(soup.triangles.size());
  return data;
}

Box soup_box(const builder::TriangleSoup& soup) {
  Box b;
  for (int k = 0; k < 3; ++k) {
    b.lo[k] = soup.vertices[0][k];
    b.hi[k] = soup.vertices[0][k];
  }
  for (const auto& v : soup.vertices) {
    for (int k = 0; k < 3; ++k) {
      b.lo[k] = std::min(b.lo[k], v[k]);
      b.hi[k] = std::max(b.hi[k], v[k]);
    }
  }
  return b;
}

}  // namespace

format::TreeData median_tree(const builder::TriangleSoup& soup, MedianTreeOptions options) {
  std::vector<Box> boxes;
  for (uint32_t t = 0; t < soup.triangles.size(); ++t) boxes.push_back(triangle_box(soup, t));
  TmpNode root;
  for (uint32_t t = 0; t < soup.triangles.size(); ++t) root.tris.push_back(t);
  const Box box = soup_box(soup);
  split_node(root, box, boxes, options);
  return layout(soup, root, box);
}

format::TreeData single_leaf_tree(const builder::TriangleSoup& soup) {
  TmpNode root;
  for (uint32_t t = 0; t < soup.triangles.size(); ++t) root.tris.push_back(t);
  return layout(soup, root, soup_box(soup));
}

}  // namespace kdt::test
