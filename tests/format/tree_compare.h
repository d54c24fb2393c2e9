// Field-by-field (bit-for-bit for floats) comparison of a tree in memory with a view of it.
#pragma once

#include <catch2/catch.hpp>
#include <cstring>

#include "format/kdt_file.h"

namespace kdt::test {

template <typename T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

inline void require_same_tree(const format::TreeData& t, const format::TreeView& v) {
  REQUIRE(v.scene != nullptr);
  const format::SceneInfo& s = *v.scene;
  for (int k = 0; k < 3; ++k) {
    CHECK(same_bits(s.bounds_min[k], t.scene.bounds_min[k]));
    CHECK(same_bits(s.bounds_max[k], t.scene.bounds_max[k]));
    CHECK(same_bits(s.frame_origin[k], t.scene.frame_origin[k]));
  }
  CHECK(s.node_count == t.scene.node_count);
  CHECK(s.ref_count == t.scene.ref_count);
  CHECK(s.triangle_count == t.scene.triangle_count);
  CHECK(s.max_depth == t.scene.max_depth);
  CHECK(s.mesh_face_count == t.scene.mesh_face_count);

  REQUIRE(v.nodes.size() == t.nodes.size());
  size_t node_mismatches = 0;
  for (size_t i = 0; i < t.nodes.size(); ++i)
    node_mismatches += v.nodes[i].bits != t.nodes[i].bits || v.nodes[i].first_ref != t.nodes[i].first_ref;
  CHECK(node_mismatches == 0);

  REQUIRE(v.leaf_refs.size() == t.leaf_refs.size());
  CHECK(std::equal(v.leaf_refs.begin(), v.leaf_refs.end(), t.leaf_refs.begin()));

  REQUIRE(v.triangles.size() == t.triangles.size());
  size_t record_mismatches = 0;
  for (size_t i = 0; i < t.triangles.size(); ++i) {
    const auto& a = v.triangles[i];
    const auto& b = t.triangles[i];
    for (int e = 0; e < 3; ++e)
      for (int k = 0; k < 6; ++k) record_mismatches += !same_bits(a.edge[e][k], b.edge[e][k]);
    for (int k = 0; k < 3; ++k)
      record_mismatches += !same_bits(a.v0[k], b.v0[k]) + !same_bits(a.normal[k], b.normal[k]);
  }
  CHECK(record_mismatches == 0);

  REQUIRE(v.face_ids.size() == t.face_ids.size());
  CHECK(std::equal(v.face_ids.begin(), v.face_ids.end(), t.face_ids.begin()));
  for (uint32_t i = 0; i < t.triangles.size(); ++i)
    CHECK(v.face_id(i) == (t.face_ids.empty() ? i : t.face_ids[i]));

  REQUIRE((v.build_info != nullptr) == t.has_build_info);
  if (t.has_build_info) {
    const format::BuildInfo& a = *v.build_info;
    const format::BuildInfo& b = t.build_info;
    CHECK(a.traversal_cost == b.traversal_cost);
    CHECK(a.intersection_cost == b.intersection_cost);
    CHECK(a.empty_bonus == b.empty_bonus);
    CHECK(a.max_leaf_size == b.max_leaf_size);
    CHECK(a.max_depth_limit == b.max_depth_limit);
    CHECK(a.threads == b.threads);
    CHECK(a.build_seconds == b.build_seconds);
    CHECK(a.sah_cost == b.sah_cost);
    CHECK(a.dropped_degenerate == b.dropped_degenerate);
    CHECK(a.leaf_count == b.leaf_count);
    CHECK(a.empty_leaf_count == b.empty_leaf_count);
  }
}

}  // namespace kdt::test
