// kdbuild's path: the tree built with defer_records (no triangle records held) and written with
// record_source must be byte for byte the file of the tree built with its records, in every
// mode (robust, ropes), with and without face ids, and with scaled records (a tiny mesh).
#include <catch2/catch.hpp>

#include <filesystem>

#include "builder/build.h"
#include "builder/record_source.h"
#include "file_bytes.h"
#include "temp_dir.h"
#include "test_meshes.h"

namespace {

using kdt::test::file_bytes;

void check_same_file(const kdt::builder::TriangleSoup& soup, kdt::builder::BuildOptions options) {
  kdt::test::TempDir dir;
  options.reproducible = true;
  const std::string held = dir.file("held.kdt"), deferred = dir.file("deferred.kdt");
  const kdt::format::TreeData whole = kdt::builder::build_tree(soup, options);
  kdt::format::write_tree(held, whole);
  options.defer_records = true;
  const kdt::format::TreeData rest = kdt::builder::build_tree(soup, options);
  CHECK(rest.triangles.empty());
  CHECK(rest.build_info.sah_cost == whole.build_info.sah_cost);
  kdt::format::write_tree(deferred, rest, kdt::builder::record_source(soup, rest));
  const std::vector<char> a = file_bytes(held), b = file_bytes(deferred);
  REQUIRE(a.size() > 0);
  const bool same_bytes = a == b;  // not CHECK(a == b): Catch would print both files
  CHECK(same_bytes);
}

}  // namespace

TEST_CASE("records made while writing: the same file as records held", "[builder][records]") {
  for (const char* name : {"spot patch", "spot.ply", "teapot.ply"}) {
    INFO(name);
    const kdt::builder::TriangleSoup soup = kdt::test::load_sample(name);
    kdt::builder::BuildOptions options;
    check_same_file(soup, options);
    options.robust = true;
    check_same_file(soup, options);
    options.robust = false;
    options.ropes = true;
    check_same_file(soup, options);
  }
}

TEST_CASE("records made while writing: scaled records and face ids", "[builder][records]") {
  kdt::builder::TriangleSoup soup = kdt::test::load_sample("teapot.ply");
  for (auto& v : soup.vertices)
    for (float& c : v) c = std::ldexp(c, -40);  // records scaled (RECORD_SCALE)
  // A degenerate face first: every record's face id is shifted (FACE_IDS present).
  soup.triangles.insert(soup.triangles.begin(), {0, 0, 0});
  kdt::builder::BuildOptions options;
  const kdt::format::TreeData tree = kdt::builder::build_tree(soup, options);
  REQUIRE(tree.record_scale.scale_log2 != 0);
  REQUIRE(!tree.face_ids.empty());
  check_same_file(soup, options);
  options.robust = true;
  check_same_file(soup, options);
}
