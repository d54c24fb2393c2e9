// The sweep builder against a deliberately simple O(N^2)-per-node builder written here: same
// cost model, same candidate planes (the faces of each triangle's clipped bounds), counts
// N_L / N_P / N_R found by looping over all triangles of the node. Both share only clip_bounds,
// which test_clip_box checks against CGAL's exact construction, and the area fractions'
// arithmetic (SplitAreas). Triangles go to the children by
// Wald & Havran's rule, and at every split the counts costed must be the children's sizes (the
// SAH estimate is the cost of the split made). The trees must be identical and their SAH costs
// equal.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <memory>

#include "builder/build.h"
#include "builder/clip_box.h"
#include "builder/sah_cost.h"
#include "exact_oracle.h"
#include "synthetic_scenes.h"
#include "test_meshes.h"

namespace {

using kdt::builder::Box3f;
using kdt::test::Tri;

struct Item {
  uint32_t tri;
  Box3f bounds;  // clipped to the node box
};

struct BruteNode {
  int axis = 3;
  float split = 0;
  std::unique_ptr<BruteNode> child[2];
  std::vector<uint32_t> refs;
};

struct BruteBuilder {
  const std::vector<Tri>& tris;
  double kt, ki, bonus;
  uint32_t leaf_size;
  int max_depth;

  static double area(double dx, double dy, double dz) { return dx * dy + dy * dz + dz * dx; }
  double cost(double pl, double pr, size_t nl, size_t nr) const {
    const double factor = (nl == 0 || nr == 0) ? 1.0 - bonus : 1.0;
    return kt + ki * (pl * double(nl) + pr * double(nr)) * factor;
  }

  std::unique_ptr<BruteNode> build(const std::vector<Item>& items, const Box3f& box, int depth) const {
    auto node = std::make_unique<BruteNode>();
    const size_t n = items.size();
    const double d[3] = {double(box.hi[0]) - double(box.lo[0]), double(box.hi[1]) - double(box.lo[1]),
                         double(box.hi[2]) - double(box.lo[2])};
    const double a = area(d[0], d[1], d[2]);
    double best = std::numeric_limits<double>::infinity();
    int best_axis = -1;
    float best_pos = 0;
    bool best_left = true;
    size_t best_counts[3] = {0, 0, 0};  // N_L, N_R, N_P of the best plane
    if (n > leaf_size && depth < max_depth && a > 0) {
      for (int k = 0; k < 3; ++k) {
        for (const Item& candidate : items) {
          for (float p : {candidate.bounds.lo[k], candidate.bounds.hi[k]}) {
            if (!(p > box.lo[k] && p < box.hi[k])) continue;
            size_t nl = 0, nr = 0, np = 0;
            for (const Item& it : items) {
              if (it.bounds.lo[k] == p && it.bounds.hi[k] == p) ++np;
              else {
                if (it.bounds.lo[k] < p) ++nl;
                if (it.bounds.hi[k] > p) ++nr;
              }
            }
            // The builder's arithmetic for the children's area fractions (the sweep's counts and
            // candidates are what this test checks; the formula is one line of sah_cost.h).
            const kdt::builder::SplitAreas areas(d, k);
            const double pl = areas.fraction(double(p) - double(box.lo[k]));
            const double pr = areas.fraction(double(box.hi[k]) - double(p));
            const double c_left = cost(pl, pr, nl + np, nr), c_right = cost(pl, pr, nl, nr + np);
            const double c = std::min(c_left, c_right);
            // Ties: lower axis, then lower position (as a sweep over x, y, z in order finds them).
            if (c < best || (c == best && (k < best_axis || (k == best_axis && p < best_pos)))) {
              best = c, best_axis = k, best_pos = p, best_left = c_left <= c_right;
              best_counts[0] = nl, best_counts[1] = nr, best_counts[2] = np;
            }
          }
        }
      }
    }
    if (best_axis < 0 || !(best < ki * double(n))) {
      for (const Item& it : items) node->refs.push_back(it.tri);
      return node;
    }
    const int k = best_axis;
    const float p = best_pos;
    Box3f below = box, above = box;
    below.hi[k] = p;
    above.lo[k] = p;
    // Wald & Havran's classification, from the clipped bounds [lo, hi] on axis k: hi <= p below
    // only, lo >= p above only, flat at p the cheaper side, lo < p < hi both (clipped again).
    std::vector<Item> left, right;
    for (const Item& it : items) {
      const float lo = it.bounds.lo[k], hi = it.bounds.hi[k];
      if (lo == p && hi == p) (best_left ? left : right).push_back(it);
      else if (hi <= p) left.push_back(it);
      else if (lo >= p) right.push_back(it);
      else {
        const Tri& t = tris[it.tri];
        Item clipped{it.tri, {}};
        if (kdt::builder::clip_bounds(t[0], t[1], t[2], below, clipped.bounds) && clipped.bounds.lo[k] < p)
          left.push_back(clipped);
        if (kdt::builder::clip_bounds(t[0], t[1], t[2], above, clipped.bounds) && clipped.bounds.hi[k] > p)
          right.push_back(clipped);
      }
    }
    // The cost the search found is the cost of the split made: its counts are the children's.
    const size_t best_nl = best_counts[0] + (best_left ? best_counts[2] : 0);
    const size_t best_nr = best_counts[1] + (best_left ? 0 : best_counts[2]);
    REQUIRE(left.size() == best_nl);
    REQUIRE(right.size() == best_nr);
    node->axis = k;
    node->split = p;
    node->child[0] = build(left, below, depth + 1);
    node->child[1] = build(right, above, depth + 1);
    return node;
  }
};

double brute_cost(const BruteNode& n, const Box3f& box, double root_area, double kt, double ki) {
  const double a = BruteBuilder::area(double(box.hi[0]) - box.lo[0], double(box.hi[1]) - box.lo[1],
                                      double(box.hi[2]) - box.lo[2]) / root_area;
  if (n.axis == 3) return ki * double(n.refs.size()) * a;
  Box3f below = box, above = box;
  below.hi[n.axis] = n.split;
  above.lo[n.axis] = n.split;
  return kt * a + brute_cost(*n.child[0], below, root_area, kt, ki) + brute_cost(*n.child[1], above, root_area, kt, ki);
}

// Same shape, planes and leaf contents.
bool same_tree(const kdt::format::TreeData& tree, uint32_t index, const BruteNode& b) {
  const kdt::format::Node& n = tree.nodes[index];
  if (n.is_leaf() != (b.axis == 3)) return false;
  if (n.is_leaf()) {
    const auto* refs = tree.leaf_refs.data() + n.first_ref;
    return std::vector<uint32_t>(refs, refs + n.ref_count()) == b.refs;
  }
  return int(n.axis()) == b.axis && n.split == b.split && same_tree(tree, n.first_child(), *b.child[0]) &&
         same_tree(tree, n.first_child() + 1, *b.child[1]);
}

void compare_with_brute_force(const kdt::builder::TriangleSoup& soup, const kdt::builder::BuildOptions& options) {
  const kdt::format::TreeData tree = kdt::builder::build_tree(soup, options);
  const std::vector<Tri> tris = kdt::test::kept_triangles(soup, tree);
  Box3f root;
  for (int k = 0; k < 3; ++k) root.lo[k] = tree.scene.bounds_min[k], root.hi[k] = tree.scene.bounds_max[k];
  std::vector<Item> items;
  for (uint32_t t = 0; t < tris.size(); ++t) {
    Item it{t, {}};
    REQUIRE(kdt::builder::clip_bounds(tris[t][0], tris[t][1], tris[t][2], root, it.bounds));
    items.push_back(it);
  }
  const BruteBuilder brute{tris, options.traversal_cost, options.intersection_cost, options.empty_bonus,
                           options.max_leaf_size,
                           options.max_depth >= 0 ? options.max_depth : kdt::builder::default_max_depth(tris.size())};
  const auto brute_root = brute.build(items, root, 0);
  const double root_area = BruteBuilder::area(double(root.hi[0]) - root.lo[0], double(root.hi[1]) - root.lo[1],
                                              double(root.hi[2]) - root.lo[2]);
  const double expected = brute_cost(*brute_root, root, root_area, options.traversal_cost, options.intersection_cost);
  const double ours = kdt::test::tree_sah_cost(tree, options.traversal_cost, options.intersection_cost);
  INFO(soup.source << ": sweep SAH " << ours << ", brute force " << expected << ", " << tree.nodes.size() << " nodes");
  CHECK(std::abs(ours - expected) <= 1e-9 * expected);
  CHECK(same_tree(tree, 0, *brute_root));
}

}  // namespace

TEST_CASE("SAH sweep equals a brute-force builder over the same candidate planes", "[builder][sah]") {
  kdt::builder::BuildOptions defaults;
  SECTION("spot patch") { compare_with_brute_force(kdt::test::spot_patch(), defaults); }
  SECTION("random triangles") { compare_with_brute_force(kdt::test::random_triangles(300, 9, 0.15f), defaults); }
  SECTION("architectural grid (planar triangles)") { compare_with_brute_force(kdt::test::architectural_grid(4), defaults); }
  SECTION("touching tetrahedra, tiny and huge triangles") { compare_with_brute_force(kdt::test::touching_and_scales(), defaults); }
  SECTION("other costs, leaf size and depth") {
    kdt::builder::BuildOptions options;
    options.traversal_cost = 15, options.intersection_cost = 20, options.empty_bonus = 0.2f;
    options.max_leaf_size = 3, options.max_depth = 12;
    compare_with_brute_force(kdt::test::random_triangles(250, 4, 0.2f, 1e6f), options);
    compare_with_brute_force(kdt::test::architectural_grid(3), options);
  }
}
