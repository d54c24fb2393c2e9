// builder/ply_writer: what it writes reads back through load_mesh (whose PLY reader
// test_mesh_reference.cpp checks against OpenMesh) as the same vertices and triangles; a writer
// given fewer faces than it announced, or a path it cannot create, leaves no file.
#include <catch2/catch.hpp>

#include <filesystem>

#include "builder/ply_writer.h"
#include "temp_dir.h"
#include "test_meshes.h"

using Catch::Matchers::Contains;

TEST_CASE("PLY written reads back as the same mesh", "[builder][ply]") {
  kdt::test::TempDir dir;
  for (const char* name : {"spot.ply", "teapot.ply"}) {
    INFO(name);
    const kdt::builder::TriangleSoup soup = kdt::test::load_sample(name);
    const std::string path = dir.file(std::string("copy-") + name);
    kdt::builder::write_ply(path, soup, "a copy");
    const kdt::builder::TriangleSoup back = kdt::builder::load_mesh(path);
    CHECK(back.vertices == soup.vertices);
    CHECK(back.triangles == soup.triangles);
  }
}

TEST_CASE("PLY writer: a short mesh or a bad path leaves no file", "[builder][ply]") {
  kdt::test::TempDir dir;
  const kdt::builder::TriangleSoup soup = kdt::test::load_sample("spot.ply");
  const std::string path = dir.file("short.ply");
  {
    kdt::builder::PlyWriter writer(path, soup.vertices, 3, "three faces announced");
    writer.face(0, 1, 2);
    CHECK_THROWS_WITH(writer.commit(), Contains("1 faces written, 3 announced"));
  }
  CHECK_THROWS_WITH(kdt::builder::write_ply(dir.file("no/such/dir/x.ply"), soup, "x"), Contains("cannot create"));
  CHECK(std::filesystem::is_empty(dir.path));
}
