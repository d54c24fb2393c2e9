// Write a tree, map it back, and find every field unchanged; the writer's bytes follow the spec.
#include <catch2/catch.hpp>
#include <filesystem>

#include "file_assembly.h"
#include "format/kdt_file.h"
#include "synthetic_tree.h"
#include "tree_compare.h"

using namespace kdt;

TEST_CASE("round trip of synthetic trees through a file", "[format]") {
  test::TempDir dir;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    test::SyntheticOptions opt;
    opt.triangles = 20 + 15 * seed;
    opt.face_ids = seed % 2 == 1;
    opt.build_info = seed % 3 != 0;
    const format::TreeData tree = test::synthetic_tree(seed, opt);
    REQUIRE(tree.nodes.size() > 5);  // a real tree, not a lone leaf
    const std::string path = dir.file("tree" + std::to_string(seed) + ".kdt");
    format::write_tree(path, tree);
    const format::MappedTree mapped = format::MappedTree::open(path);
    INFO("seed " << seed);
    test::require_same_tree(tree, mapped.view());
    CHECK(mapped.file_size() == std::filesystem::file_size(path));
    CHECK(mapped.header().version_major == format::kVersionMajor);
    CHECK(mapped.sections().size() == 4u + opt.face_ids + opt.build_info);
  }
}

TEST_CASE("a tree without triangles and with a single empty leaf round-trips", "[format]") {
  test::TempDir dir;
  test::SyntheticOptions opt;
  opt.triangles = 0;
  const format::TreeData tree = test::synthetic_tree(3, opt);
  REQUIRE(tree.nodes.size() == 1);
  format::write_tree(dir.file("empty.kdt"), tree);
  test::require_same_tree(tree, format::MappedTree::open(dir.file("empty.kdt")).view());
}

TEST_CASE("the writer's bytes are the layout of the spec", "[format]") {
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    test::SyntheticOptions opt;
    opt.face_ids = seed != 2;
    opt.build_info = seed != 3;
    const format::TreeData tree = test::synthetic_tree(seed, opt);
    const std::vector<unsigned char> written = format::serialize_tree(tree);
    CHECK(written == test::assemble(test::sections_of(tree)));
    for (const format::SectionEntry& e : test::directory_of(written)) {
      CHECK(e.offset % 64 == 0);
      const bool optional = e.kind == uint32_t(format::SectionKind::kFaceIds) ||
                            e.kind == uint32_t(format::SectionKind::kBuildInfo);
      CHECK(e.flags == (optional ? format::kSectionOptional : 0u));
    }
  }
}

TEST_CASE("a moved MappedTree keeps its view", "[format]") {
  test::TempDir dir;
  const format::TreeData tree = test::synthetic_tree(9);
  format::write_tree(dir.file("t.kdt"), tree);
  format::MappedTree a = format::MappedTree::open(dir.file("t.kdt"));
  format::MappedTree b = std::move(a);
  test::require_same_tree(tree, b.view());
  CHECK(b.path() == dir.file("t.kdt"));
}
