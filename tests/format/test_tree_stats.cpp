// Tree statistics against values worked out by hand, and against a brute-force recount.
#include <catch2/catch.hpp>

#include "format/tree_stats.h"
#include "synthetic_tree.h"

using namespace kdt;

TEST_CASE("SAH statistics of a hand-made tree", "[format][stats]") {
  // Box [0,2]x[0,1]x[0,1] (area 10), split at x = 1 into two unit cubes (area 6 each); the right
  // cube split at y = 0.25 into [1,2]x[0,0.25]x[0,1] (area 3) and [1,2]x[0.25,1]x[0,1] (area 5).
  format::TreeData t;
  for (int k = 0; k < 3; ++k) t.scene.bounds_max[k] = 1.0f;
  t.scene.bounds_max[0] = 2.0f;
  t.nodes = {format::Node::make_inner(format::kAxisX, 1.0f, 1), format::Node::make_leaf(0, 2),
             format::Node::make_inner(format::kAxisY, 0.25f, 3), format::Node::make_leaf(2, 0),
             format::Node::make_leaf(2, 3)};
  t.leaf_refs = {0, 1, 0, 1, 2};
  t.triangles.resize(3);
  const format::TreeStats s = format::compute_stats(format::view_of(t), 1.0f, 1.5f);
  CHECK(s.nodes == 5);
  CHECK(s.inner_nodes == 2);
  CHECK(s.leaves == 3);
  CHECK(s.empty_leaves == 1);
  CHECK(s.max_depth == 2);
  CHECK(s.mean_leaf_depth == Approx(5.0 / 3));
  CHECK(s.references == 5);
  CHECK(s.references_per_triangle == Approx(5.0 / 3));
  CHECK(s.largest_leaf == 3);
  REQUIRE(s.leaf_size_histogram.size() == 17);
  CHECK(s.leaf_size_histogram[0] == 1);
  CHECK(s.leaf_size_histogram[2] == 1);
  CHECK(s.leaf_size_histogram[3] == 1);
  CHECK(s.expected_traversals == Approx(1.0 + 6.0 / 10));
  CHECK(s.expected_intersections == Approx(6.0 / 10 * 2 + 3.0 / 10 * 0 + 5.0 / 10 * 3));
  CHECK(s.sah_cost == Approx(1.0 * 1.6 + 1.5 * 2.7));
  CHECK(format::compute_stats(format::view_of(t), 2.0f, 1.0f).sah_cost == Approx(2.0 * 1.6 + 2.7));
}

TEST_CASE("statistics of synthetic trees agree with a recount", "[format][stats]") {
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    const format::TreeData t = test::synthetic_tree(seed);
    const format::TreeStats s = format::compute_stats(format::view_of(t), 1.0f, 1.5f);
    uint32_t leaves = 0;
    uint64_t refs = 0;
    for (const auto& n : t.nodes)
      if (n.is_leaf()) {
        ++leaves;
        refs += n.ref_count();
      }
    CHECK(s.leaves == leaves);
    CHECK(s.inner_nodes + s.leaves == t.nodes.size());
    CHECK(s.references == refs);
    CHECK(s.max_depth == t.scene.max_depth);
    uint64_t histogram_total = 0;
    for (uint64_t h : s.leaf_size_histogram) histogram_total += h;
    CHECK(histogram_total == leaves);
    // The root is always visited and every triangle sits in some leaf whose area is at most 1.
    CHECK(s.expected_traversals >= 1.0);
    CHECK(s.expected_intersections <= double(refs));
    CHECK(s.expected_intersections > 0);
  }
}
