// What ray tracing needs from the leaves, with CGAL's exact predicates and constructions as the
// oracle. A kept triangle that meets a leaf's closed box in more than the box's boundary (it
// reaches into the open box) must be referenced by that leaf. One that meets the closed box only
// in its boundary (the exact piece lies in one face plane: it touches the face from outside, or
// lies in it) may be left to the neighbours (Wald & Havran put a triangle that ends at a split
// plane on its own side only, and one lying in the plane on one side): then some leaf that
// references it must meet it in the part of the face the two leaves share. Rays crossing a face
// visit the cells on both sides at the crossing (the tracer treats planes as belonging to both
// children), so the hit is found there.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "builder/build.h"
#include "exact_oracle.h"
#include "synthetic_scenes.h"
#include "test_meshes.h"

namespace {

using kdt::builder::Box3f;
using kdt::test::Tri;

Box3f bounds_of(const Tri& t) {
  Box3f b{t[0], t[0]};
  for (const auto& v : t)
    for (int k = 0; k < 3; ++k) b.lo[k] = std::min(b.lo[k], v[k]), b.hi[k] = std::max(b.hi[k], v[k]);
  return b;
}

bool overlaps(const Box3f& a, const Box3f& b) {
  for (int k = 0; k < 3; ++k)
    if (a.hi[k] < b.lo[k] || b.hi[k] < a.lo[k]) return false;
  return true;
}

// Whether triangle ∩ closed BOX (known to be non-empty) lies in one face plane of BOX, on an axis
// where the box is not flat. Fast exact case: the triangle lies wholly on the outer side of a face
// plane (float comparisons of its vertices). Otherwise CGAL's exact construction of the piece.
bool in_box_boundary(const Tri& t, const Box3f& box) {
  for (int k = 0; k < 3; ++k) {
    if (box.lo[k] == box.hi[k]) continue;
    if (std::max({t[0][k], t[1][k], t[2][k]}) <= box.lo[k]) return true;
    if (std::min({t[0][k], t[1][k], t[2][k]}) >= box.hi[k]) return true;
  }
  const std::vector<kdt::test::ExactPoint> piece = kdt::test::exact_clip_points(t, box);
  REQUIRE(!piece.empty());  // CGAL's predicate and construction agree
  for (int k = 0; k < 3; ++k) {
    if (box.lo[k] == box.hi[k]) continue;
    for (const float face : {box.lo[k], box.hi[k]}) {
      const CGAL::Exact_rational c(face);
      if (std::all_of(piece.begin(), piece.end(), [&](const kdt::test::ExactPoint& q) { return q[k] == c; }))
        return true;
    }
  }
  return false;
}

// A uniform grid over triangle bounding boxes, only to find candidates quickly: a triangle is
// listed in every cell its closed bounding box overlaps. Cell numbers come from one monotone
// function of the coordinate, so overlapping boxes always share a cell.
class CandidateGrid {
 public:
  CandidateGrid(const std::vector<Tri>& tris, const Box3f& scene) : scene_(scene) {
    cells_.resize(size_t(kRes) * kRes * kRes);
    for (uint32_t i = 0; i < tris.size(); ++i) {
      int lo[3], hi[3];
      range(bounds_of(tris[i]), lo, hi);
      for (int x = lo[0]; x <= hi[0]; ++x)
        for (int y = lo[1]; y <= hi[1]; ++y)
          for (int z = lo[2]; z <= hi[2]; ++z) cells_[index(x, y, z)].push_back(i);
    }
  }
  std::vector<uint32_t> candidates(const Box3f& box) const {
    int lo[3], hi[3];
    range(box, lo, hi);
    std::vector<uint32_t> out;
    for (int x = lo[0]; x <= hi[0]; ++x)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int z = lo[2]; z <= hi[2]; ++z) {
          const auto& c = cells_[index(x, y, z)];
          out.insert(out.end(), c.begin(), c.end());
        }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

 private:
  static constexpr int kRes = 64;
  size_t index(int x, int y, int z) const { return (size_t(x) * kRes + size_t(y)) * kRes + size_t(z); }
  void range(const Box3f& b, int* lo, int* hi) const {
    for (int k = 0; k < 3; ++k) {
      const double ext = double(scene_.hi[k]) - scene_.lo[k];
      const auto cell = [&](float v) {
        const double c = ext > 0 ? (double(v) - scene_.lo[k]) / ext * kRes : 0;
        return std::clamp(int(std::floor(c)), 0, kRes - 1);
      };
      lo[k] = cell(b.lo[k]);
      hi[k] = cell(b.hi[k]);
    }
  }
  Box3f scene_;
  std::vector<std::vector<uint32_t>> cells_;
};

void check_no_lost_triangles(const kdt::builder::TriangleSoup& soup, const kdt::builder::BuildOptions& options = {}) {
  const kdt::format::TreeData tree = kdt::builder::build_tree(soup, options);
  const std::vector<Tri> tris = kdt::test::kept_triangles(soup, tree);
  Box3f scene;
  for (int k = 0; k < 3; ++k) scene.lo[k] = tree.scene.bounds_min[k], scene.hi[k] = tree.scene.bounds_max[k];
  for (const Tri& t : tris) {  // the scene box contains every triangle
    const Box3f b = bounds_of(t);
    for (int k = 0; k < 3; ++k) REQUIRE((b.lo[k] >= scene.lo[k] && b.hi[k] <= scene.hi[k]));
  }
  const CandidateGrid grid(tris, scene);

  struct Leaf {
    Box3f box;
    std::vector<uint32_t> refs;
  };
  std::vector<Leaf> leaves;
  std::vector<std::vector<uint32_t>> leaves_of(tris.size());
  size_t stray = 0;  // references to a triangle that does not meet the leaf's box
  kdt::test::for_each_leaf(tree, [&](uint32_t, const Box3f& box, std::span<const uint32_t> refs) {
    REQUIRE(std::is_sorted(refs.begin(), refs.end()));
    for (uint32_t r : refs) stray += !kdt::test::exactly_intersects(tris.at(r), box);
    for (uint32_t r : refs) leaves_of.at(r).push_back(uint32_t(leaves.size()));
    leaves.push_back({box, std::vector<uint32_t>(refs.begin(), refs.end())});
  });

  size_t checked = 0, in_face = 0;
  std::vector<std::pair<uint32_t, uint32_t>> missing;  // (leaf, triangle)
  for (uint32_t l = 0; l < leaves.size(); ++l) {
    const Leaf& leaf = leaves[l];
    for (uint32_t t : grid.candidates(leaf.box)) {
      if (!overlaps(bounds_of(tris[t]), leaf.box) || !kdt::test::exactly_intersects(tris[t], leaf.box)) continue;
      ++checked;
      if (std::binary_search(leaf.refs.begin(), leaf.refs.end(), t)) continue;
      if (in_box_boundary(tris[t], leaf.box)) {
        // Left to the leaves across the face: one that references it meets it in the common face.
        ++in_face;
        bool covered = false;
        for (uint32_t other : leaves_of[t]) {
          Box3f common;
          bool nonempty = true;
          for (int k = 0; k < 3; ++k) {
            common.lo[k] = std::max(leaf.box.lo[k], leaves[other].box.lo[k]);
            common.hi[k] = std::min(leaf.box.hi[k], leaves[other].box.hi[k]);
            nonempty = nonempty && common.lo[k] <= common.hi[k];
          }
          if (nonempty && kdt::test::exactly_intersects(tris[t], common)) covered = true;
        }
        if (covered) continue;
      }
      missing.push_back({l, t});
    }
  }
  INFO(soup.source << ": " << leaves.size() << " leaves, " << checked << " (leaf, triangle) contacts, "
                   << in_face << " only in the box boundary");
  if (!missing.empty()) {
    const auto& [l, t] = missing.front();
    const Box3f& b = leaves[l].box;
    FAIL("triangle " << t << " meets leaf box [" << b.lo[0] << "," << b.lo[1] << "," << b.lo[2] << "] - ["
                     << b.hi[0] << "," << b.hi[1] << "," << b.hi[2] << "] but is not referenced; "
                     << missing.size() << " such contacts");
  }
  CHECK(stray == 0);
  CHECK(checked >= tris.size());
  for (size_t t = 0; t < tris.size(); ++t) CHECK(!leaves_of[t].empty());
}

}  // namespace

TEST_CASE("no lost triangles: real meshes", "[builder][lost]") {
  for (const char* name : {"spot patch", "spot.ply", "teapot.ply"}) {
    SECTION(name) { check_no_lost_triangles(kdt::test::load_sample(name)); }
  }
}

#if !defined(__SANITIZE_ADDRESS__) && defined(NDEBUG)  // a larger mesh: too slow under the sanitizers
TEST_CASE("no lost triangles: sponza_dabrovic.ply (shared mesh)", "[builder][lost]") {
  kdt::test::on_shared_mesh("sponza_dabrovic.ply", [](const auto& soup) { check_no_lost_triangles(soup); });
}
#endif

// The binned top levels (builder/binned_levels.cpp) classify and clip by their own code: every
// level binned down to nodes of 64 references.
TEST_CASE("no lost triangles: binned top levels", "[builder][lost][binned]") {
  kdt::builder::BuildOptions options;
  options.binned_above = 64;
  SECTION("spot.ply") { check_no_lost_triangles(kdt::test::load_sample("spot.ply"), options); }
  SECTION("teapot.ply") { check_no_lost_triangles(kdt::test::load_sample("teapot.ply"), options); }
  SECTION("architectural grid (triangles in split planes)") { check_no_lost_triangles(kdt::test::architectural_grid(6), options); }
  SECTION("touching tetrahedra, tiny and huge triangles") { check_no_lost_triangles(kdt::test::touching_and_scales(), options); }
  SECTION("random triangles offset by 1e6") { check_no_lost_triangles(kdt::test::random_triangles(300, 6, 0.1f, 1e6f), options); }
}

TEST_CASE("no lost triangles: synthetic hard cases", "[builder][lost]") {
  SECTION("architectural grid of axis-aligned quads") { check_no_lost_triangles(kdt::test::architectural_grid(6)); }
  SECTION("architectural grid far from the origin") { check_no_lost_triangles(kdt::test::architectural_grid(5, 1e6f)); }
  SECTION("touching tetrahedra, tiny and huge triangles") { check_no_lost_triangles(kdt::test::touching_and_scales()); }
  SECTION("random triangles") { check_no_lost_triangles(kdt::test::random_triangles(400, 5, 0.1f)); }
  SECTION("random triangles offset by 1e6") { check_no_lost_triangles(kdt::test::random_triangles(300, 6, 0.1f, 1e6f)); }
  SECTION("leaf size 4 and a small depth limit") {
    kdt::builder::BuildOptions options;
    options.max_leaf_size = 4;
    options.max_depth = 6;
    check_no_lost_triangles(kdt::test::architectural_grid(4), options);
  }
}
