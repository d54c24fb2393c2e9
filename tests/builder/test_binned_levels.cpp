// The binned top levels (builder/binned_levels.cpp) against the exact sweep: the SAH cost of the
// tree within 1% of the exact sweep's, the file the same with 1 and 2 threads, and a mesh at or
// below the threshold built by the exact sweep alone (the same file as binned_above = 0).
// test_no_lost_triangles.cpp checks their leaves against CGAL's exact predicates.
#include <catch2/catch.hpp>

#include "builder/build.h"
#include "file_bytes.h"
#include "synthetic_scenes.h"
#include "test_meshes.h"

namespace {

kdt::format::TreeData build(const kdt::builder::TriangleSoup& soup, uint32_t binned_above, int threads = 0) {
  kdt::builder::BuildOptions options;
  options.binned_above = binned_above;
  options.threads = threads;
  options.reproducible = true;
  return kdt::builder::build_tree(soup, options);
}

std::vector<char> file_of(const kdt::format::TreeData& tree) { return kdt::test::written_bytes(tree); }

}  // namespace

TEST_CASE("binned top levels: SAH cost within 1% of the exact sweep's", "[builder][binned]") {
  for (const char* name : {"spot.ply", "teapot.ply"}) {
    const kdt::builder::TriangleSoup soup = kdt::test::load_sample(name);
    const double exact = build(soup, 0).build_info.sah_cost;
    for (const uint32_t above : {4096u, 2048u}) {
      const double binned = build(soup, above).build_info.sah_cost;
      INFO(name << ", binned above " << above << ": SAH " << binned << " against " << exact);
      CHECK(binned < exact * 1.01);
    }
  }
}

TEST_CASE("binned top levels: the same file with 1 and 2 threads", "[builder][binned][determinism]") {
  for (const char* name : {"spot.ply", "teapot.ply"}) {
    INFO(name);
    const kdt::builder::TriangleSoup soup = kdt::test::load_sample(name);
    const bool same = file_of(build(soup, 256, 1)) == file_of(build(soup, 256, 2));
    CHECK(same);
  }
  const kdt::builder::TriangleSoup grid = kdt::test::architectural_grid(6);
  const bool same = file_of(build(grid, 64, 1)) == file_of(build(grid, 64, 2));
  CHECK(same);
  // Nodes larger than the binned levels' parallel grain (16,384): their histograms are counted by
  // both threads and summed.
  const kdt::builder::TriangleSoup many = kdt::test::random_triangles(40000, 3, 0.02f);
  const bool same_large = file_of(build(many, 1024, 1)) == file_of(build(many, 1024, 2));
  CHECK(same_large);
}

TEST_CASE("binned top levels: the leaf size holds", "[builder][binned]") {
  const kdt::builder::TriangleSoup soup = kdt::test::load_sample("teapot.ply");
  kdt::builder::BuildOptions options;
  options.binned_above = 64;
  options.max_leaf_size = uint32_t(soup.triangles.size());  // no node may be split
  const kdt::format::TreeData tree = kdt::builder::build_tree(soup, options);
  CHECK(tree.nodes.size() == 1);
}

TEST_CASE("binned top levels: a mesh at the threshold is swept exactly", "[builder][binned]") {
  const kdt::builder::TriangleSoup soup = kdt::test::load_sample("spot.ply");
  const uint32_t n = uint32_t(soup.triangles.size());
  const bool at_threshold_exact = file_of(build(soup, n)) == file_of(build(soup, 0));
  CHECK(at_threshold_exact);
  const bool below_binned = file_of(build(soup, n - 1)) == file_of(build(soup, 0));
  CHECK(!below_binned);  // one reference more than the threshold: the root is binned
}
