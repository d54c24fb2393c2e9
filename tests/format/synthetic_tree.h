// Small but real kd-trees made in code, for the format tests and the fuzzer's seed corpus:
// random triangles, random split planes inside each node's box, breadth-first node order, and
// leaves that reference every triangle whose bounding box touches theirs.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <random>

#include "format/kdt_file.h"

namespace kdt::test {

struct SyntheticOptions {
  uint32_t triangles = 40;
  uint32_t max_depth = 5;
  float offset = 1000.0f;  // scene centre, far from the origin as real scenes may be
  bool face_ids = true;
  bool build_info = true;
};

inline format::TriangleRecord record_of(const std::array<std::array<float, 3>, 3>& v,
                                        const float origin[3]) {
  double p[3][3];
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) p[i][k] = double(v[i][k]) - origin[k];
  format::TriangleRecord r{};
  for (int i = 0; i < 3; ++i) {
    const double* a = p[i];
    const double* b = p[(i + 1) % 3];
    const double m[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    for (int k = 0; k < 3; ++k) {
      r.edge[i][k] = float(b[k] - a[k]);
      r.edge[i][3 + k] = float(m[k]);
    }
  }
  const double e1[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
  const double e2[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
  const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
  for (int k = 0; k < 3; ++k) {
    r.v0[k] = float(p[0][k]);
    r.normal[k] = float(n[k]);
  }
  return r;
}

inline format::TreeData synthetic_tree(uint32_t seed, const SyntheticOptions& opt = {}) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-10.0f, 10.0f), unit(0.0f, 1.0f);
  format::TreeData t;

  // Triangles and their bounding boxes (in world coordinates).
  std::vector<std::array<std::array<float, 3>, 3>> tris(opt.triangles);
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (auto& tri : tris) {
    const float c[3] = {coord(rng), coord(rng), coord(rng)};
    for (auto& v : tri)
      for (int k = 0; k < 3; ++k) {
        v[k] = opt.offset + c[k] + 0.2f * coord(rng);
        lo[k] = std::min(lo[k], v[k]);
        hi[k] = std::max(hi[k], v[k]);
      }
  }
  if (tris.empty())
    for (int k = 0; k < 3; ++k) lo[k] = hi[k] = opt.offset;
  for (int k = 0; k < 3; ++k) {
    t.scene.bounds_min[k] = lo[k];
    t.scene.bounds_max[k] = hi[k];
    t.scene.frame_origin[k] = 0.5f * (lo[k] + hi[k]);
  }
  for (const auto& tri : tris) t.triangles.push_back(record_of(tri, t.scene.frame_origin));

  // Breadth-first: a node's children are appended when it is taken from the queue.
  struct Pending {
    uint32_t node, depth;
    float lo[3], hi[3];
  };
  std::deque<Pending> queue;
  Pending root{0, 0, {}, {}};
  std::copy(lo, lo + 3, root.lo);
  std::copy(hi, hi + 3, root.hi);
  queue.push_back(root);
  t.nodes.resize(1);
  uint32_t max_depth = 0;
  while (!queue.empty()) {
    const Pending p = queue.front();
    queue.pop_front();
    std::vector<uint32_t> inside;
    for (uint32_t i = 0; i < tris.size(); ++i) {
      bool overlaps = true;
      for (int k = 0; k < 3; ++k) {
        const float a = std::min({tris[i][0][k], tris[i][1][k], tris[i][2][k]});
        const float b = std::max({tris[i][0][k], tris[i][1][k], tris[i][2][k]});
        overlaps = overlaps && a <= p.hi[k] && b >= p.lo[k];
      }
      if (overlaps) inside.push_back(i);
    }
    if (p.depth < opt.max_depth && inside.size() > 2 && rng() % 5 != 0) {
      const uint32_t axis = uint32_t(rng() % 3);
      const float split = p.lo[axis] + (0.25f + 0.5f * unit(rng)) * (p.hi[axis] - p.lo[axis]);
      const uint32_t first = uint32_t(t.nodes.size());
      t.nodes.resize(t.nodes.size() + 2);
      t.nodes[p.node] = format::Node::make_inner(axis, split, first);
      Pending below = p, above = p;
      below.node = first;
      above.node = first + 1;
      below.depth = above.depth = p.depth + 1;
      below.hi[axis] = split;
      above.lo[axis] = split;
      queue.push_back(below);
      queue.push_back(above);
    } else {
      t.nodes[p.node] = format::Node::make_leaf(uint32_t(t.leaf_refs.size()), uint32_t(inside.size()));
      t.leaf_refs.insert(t.leaf_refs.end(), inside.begin(), inside.end());
      max_depth = std::max(max_depth, p.depth);
    }
  }

  t.scene.node_count = uint32_t(t.nodes.size());
  t.scene.ref_count = uint32_t(t.leaf_refs.size());
  t.scene.triangle_count = uint32_t(t.triangles.size());
  t.scene.max_depth = max_depth;
  t.scene.mesh_face_count = opt.triangles + 3;
  if (opt.face_ids)
    for (uint32_t i = 0; i < opt.triangles; ++i) t.face_ids.push_back((i * 7 + 2) % t.scene.mesh_face_count);
  if (opt.build_info) {
    t.has_build_info = true;
    t.build_info.traversal_cost = 1.0f;
    t.build_info.intersection_cost = 1.5f;
    t.build_info.empty_bonus = 0.8f;
    t.build_info.max_leaf_size = 2;
    t.build_info.max_depth_limit = opt.max_depth;
    t.build_info.threads = 2;
    t.build_info.build_seconds = 0.001 * (seed + 1);
    t.build_info.sah_cost = 12.5;
    t.build_info.dropped_degenerate = seed % 3;
    t.build_info.leaf_count = uint32_t((t.nodes.size() + 1) / 2);
    t.build_info.empty_leaf_count = 0;
  }
  return t;
}

// A fixed tree of 7 nodes (root, two inner children, four leaves) over 4 triangles, for tests
// that damage one named node: 0 -> (1, 2), 1 -> (3, 4), 2 -> (5, 6), leaves 3..6.
inline format::TreeData fixed_tree() {
  format::TreeData t;
  const float origin[3] = {0.5f, 0.5f, 0.5f};
  const std::array<std::array<std::array<float, 3>, 3>, 4> tris = {{
      {{{0.1f, 0.1f, 0.1f}, {0.4f, 0.1f, 0.2f}, {0.2f, 0.4f, 0.3f}}},
      {{{0.6f, 0.1f, 0.1f}, {0.9f, 0.2f, 0.2f}, {0.7f, 0.4f, 0.3f}}},
      {{{0.1f, 0.6f, 0.5f}, {0.4f, 0.7f, 0.6f}, {0.2f, 0.9f, 0.7f}}},
      {{{0.6f, 0.6f, 0.5f}, {0.9f, 0.7f, 0.8f}, {0.7f, 0.9f, 0.9f}}},
  }};
  for (int k = 0; k < 3; ++k) {
    t.scene.bounds_min[k] = 0.0f;
    t.scene.bounds_max[k] = 1.0f;
    t.scene.frame_origin[k] = origin[k];
  }
  for (const auto& tri : tris) t.triangles.push_back(record_of(tri, origin));
  t.nodes = {format::Node::make_inner(format::kAxisY, 0.5f, 1),
             format::Node::make_inner(format::kAxisX, 0.5f, 3),
             format::Node::make_inner(format::kAxisX, 0.5f, 5),
             format::Node::make_leaf(0, 1), format::Node::make_leaf(1, 1),
             format::Node::make_leaf(2, 1), format::Node::make_leaf(3, 1)};
  t.leaf_refs = {0, 1, 2, 3};
  t.scene.node_count = 7;
  t.scene.ref_count = 4;
  t.scene.triangle_count = 4;
  t.scene.max_depth = 2;
  t.scene.mesh_face_count = 4;
  return t;
}

}  // namespace kdt::test
