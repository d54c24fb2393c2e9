// Triangle records in depth-first first-meeting order (builder/record_order.h): checked on a
// built tree by walking it again, and the face ids checked against the mesh geometry.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "builder/build.h"
#include "builder/record_order.h"
#include "synthetic_scenes.h"

namespace {

using kdt::format::Node;

// Record indices in the order a recursive depth-first walk (below child first) meets them.
void first_meetings(const kdt::format::TreeData& tree, uint32_t index, std::vector<bool>& seen,
                    std::vector<uint32_t>& order) {
  const Node& node = tree.nodes[index];
  if (!node.is_leaf()) {
    first_meetings(tree, node.first_child(), seen, order);
    first_meetings(tree, node.first_child() + 1, seen, order);
    return;
  }
  for (uint32_t i = 0; i < node.ref_count(); ++i) {
    const uint32_t r = tree.leaf_refs[node.first_ref + i];
    if (!seen[r]) {
      seen[r] = true;
      order.push_back(r);
    }
  }
}

}  // namespace

TEST_CASE("records are numbered in depth-first first-meeting order, leaves ascending", "[builder][records]") {
  const auto soup = kdt::test::random_triangles(3000, 7, 0.05f);
  const auto tree = kdt::builder::build_tree(soup, {});
  const size_t n = tree.triangles.size();
  REQUIRE(n == soup.triangles.size());
  std::vector<bool> seen(n, false);
  std::vector<uint32_t> order;
  first_meetings(tree, 0, seen, order);
  REQUIRE(order.size() == n);  // every record is in some leaf
  for (size_t k = 0; k < n; ++k) REQUIRE(order[k] == k);
  for (const Node& node : tree.nodes)
    if (node.is_leaf())
      CHECK(std::is_sorted(tree.leaf_refs.begin() + node.first_ref,
                           tree.leaf_refs.begin() + node.first_ref + node.ref_count()));

  // The face ids are a permutation of the faces, and record k is the geometry of its face.
  REQUIRE(tree.face_ids.size() == n);
  std::vector<uint32_t> faces = tree.face_ids;
  std::sort(faces.begin(), faces.end());
  for (size_t k = 0; k < n; ++k) REQUIRE(faces[k] == k);
  for (size_t k = 0; k < n; ++k) {
    const auto& v0 = soup.vertices[soup.triangles[tree.face_ids[k]][0]];
    for (int a = 0; a < 3; ++a)
      REQUIRE(double(tree.triangles[k].v0[a]) + double(tree.scene.frame_origin[a]) ==
              Approx(double(v0[a])).margin(1e-6));
  }
}

TEST_CASE("the record order keeps leaves' reference lists and handles unreferenced records", "[builder][records]") {
  // Root split on x at 1: below holds records {2, 0}, above {0, 3}; record 1 is in no leaf.
  std::vector<Node> nodes = {Node::make_inner(0, 1.0f, 1), Node::make_leaf(0, 2), Node::make_leaf(2, 2)};
  std::vector<uint32_t> refs = {0, 2, 0, 3};
  const auto old_of_new = kdt::builder::depth_first_record_order(nodes, refs, 4);
  CHECK(old_of_new == std::vector<uint32_t>{0, 2, 3, 1});
  CHECK(refs == std::vector<uint32_t>{0, 1, 0, 2});
}
