// One defect at a time, with every checksum valid, so that the deep check itself must find it;
// the message names the file, the section and the problem.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <functional>

#include "file_assembly.h"
#include "format/kdt_file.h"
#include "synthetic_tree.h"

using namespace kdt;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

using format::Node;

std::string rejection(const std::vector<unsigned char>& file) {
  try {
    format::parse_tree(file, "scene.kdt");
  } catch (const format::FormatError& e) {
    return e.what();
  }
  return "accepted";
}

std::string rejection(const std::function<void(format::TreeData&)>& damage) {
  format::TreeData t = test::fixed_tree();
  damage(t);
  return rejection(format::serialize_tree(t));
}

}  // namespace

TEST_CASE("the fixed tree itself is valid", "[format][defects]") {
  CHECK(rejection([](format::TreeData&) {}) == "accepted");
}

TEST_CASE("tree defects are found by the deep checks", "[format][defects]") {
  struct Case {
    const char* what;
    std::function<void(format::TreeData&)> damage;
    const char* message;
  };
  const Case cases[] = {
      {"child index out of range", [](auto& t) { t.nodes[2] = Node::make_inner(0, 0.5f, 6); },
       "scene.kdt: section NODES: node 2: child index 6 out of range (7 nodes)"},
      {"child index not greater than the parent's", [](auto& t) { t.nodes[2] = Node::make_inner(0, 0.5f, 1); },
       "scene.kdt: section NODES: node 2: child index 1 is not greater than its parent's index"},
      {"child pointing at itself", [](auto& t) { t.nodes[1] = Node::make_inner(0, 0.5f, 1); },
       "scene.kdt: section NODES: node 1: child index 1 is not greater"},
      {"shared child", [](auto& t) { t.nodes[2] = Node::make_inner(0, 0.5f, 3); },
       "scene.kdt: section NODES: node 2: node 3 already has another parent"},
      {"orphan node", [](auto& t) {
         t.nodes.push_back(Node::make_leaf(0, 0));
         t.scene.node_count = 8;
       }, "scene.kdt: section NODES: node 7 has no parent"},
      {"NaN split", [](auto& t) { t.nodes[0].split = std::nanf(""); },
       "scene.kdt: section NODES: node 0: split position is not finite"},
      {"infinite split", [](auto& t) { t.nodes[1].split = INFINITY; },
       "scene.kdt: section NODES: node 1: split position is not finite"},
      {"leaf range past the list", [](auto& t) { t.nodes[6] = Node::make_leaf(3, 2); },
       "scene.kdt: section NODES: leaf 6 references [3, 5), past the end of section LEAF_REFS (4 references)"},
      {"leaf range overflowing 32 bits", [](auto& t) { t.nodes[6] = Node::make_leaf(0xFFFFFFFFu, 2); },
       "scene.kdt: section NODES: leaf 6 references [4294967295, 4294967297)"},
      {"reference not below the triangle count", [](auto& t) { t.leaf_refs[2] = 4; },
       "scene.kdt: section LEAF_REFS: reference 2 is 4, not below the triangle count 4"},
      {"depth over the recorded maximum", [](auto& t) { t.scene.max_depth = 1; },
       "scene.kdt: section NODES: leaf 3 is at depth 2, deeper than the recorded maximum 1"},
      {"recorded depth over the format's limit", [](auto& t) { t.scene.max_depth = 256; },
       "scene.kdt: section SCENE: recorded maximum depth 256 exceeds the format's limit 255"},
      {"node count not matching", [](auto& t) { t.scene.node_count = 6; },
       "scene.kdt: section SCENE: node count 6 does not match section NODES (7 nodes)"},
      {"triangle count not matching", [](auto& t) { t.scene.triangle_count = 5; },
       "scene.kdt: section SCENE: triangle count 5 does not match section TRIANGLES"},
      {"no nodes", [](auto& t) {
         t.nodes.clear();
         t.scene.node_count = 0;
       }, "scene.kdt: section NODES: empty"},
      {"scene box min > max", [](auto& t) { t.scene.bounds_min[1] = 2.0f; },
       "scene.kdt: section SCENE: the scene box has min > max on axis 1"},
      {"NaN in the scene box", [](auto& t) { t.scene.bounds_max[2] = std::nanf(""); },
       "scene.kdt: section SCENE: the scene box is not finite"},
      {"infinite frame origin", [](auto& t) { t.scene.frame_origin[0] = -INFINITY; },
       "scene.kdt: section SCENE: the frame origin is not finite"},
      {"non-finite triangle record", [](auto& t) { t.triangles[3].edge[1][4] = std::nanf(""); },
       "scene.kdt: section TRIANGLES: record 3 has a non-finite value"},
      {"face id not below the mesh face count", [](auto& t) { t.face_ids = {0, 1, 9, 3}; },
       "scene.kdt: section FACE_IDS: id 2 is 9, not below the mesh face count 4"},
      {"face ids not one per triangle", [](auto& t) { t.face_ids = {0, 1}; },
       "scene.kdt: section FACE_IDS: 2 ids for 4 triangle records"},
      {"more records than mesh faces", [](auto& t) { t.scene.mesh_face_count = 3; },
       "scene.kdt: section SCENE: 4 triangle records but 3 mesh faces"},
      {"non-finite SAH cost", [](auto& t) {
         t.has_build_info = true;
         t.build_info.intersection_cost = NAN;
       }, "scene.kdt: section BUILD_INFO: the SAH costs are not finite"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    CHECK_THAT(rejection(c.damage), StartsWith(c.message));
  }
}

TEST_CASE("the writer refuses an invalid tree and writes nothing", "[format][defects]") {
  test::TempDir dir;
  format::TreeData t = test::fixed_tree();
  t.leaf_refs[0] = 17;
  const std::string path = dir.file("bad.kdt");
  CHECK_THROWS_WITH(format::write_tree(path, t),
                    StartsWith(path + ": refusing to write an invalid tree: section LEAF_REFS: reference 0"));
  CHECK(std::filesystem::is_empty(dir.path));
}

TEST_CASE("versions: a newer major is refused with a clear message, a newer minor accepted", "[format][defects]") {
  const auto sections = test::sections_of(test::fixed_tree());
  CHECK(rejection(test::assemble(sections, 2, 0)) ==
        "scene.kdt: format version 2.0 is newer than this reader (1.x); rebuild the tree or update kdt");
  CHECK_THAT(rejection(test::assemble(sections, 0, 9)), StartsWith("scene.kdt: format version 0.9 is older"));
  CHECK(rejection(test::assemble(sections, 1, 7)) == "accepted");
}

TEST_CASE("unknown sections: optional ones are skipped, required ones refused", "[format][defects]") {
  const format::TreeData tree = test::fixed_tree();
  auto sections = test::sections_of(tree);
  sections.insert(sections.begin() + 1, {99, format::kSectionOptional, std::vector<unsigned char>(40, 7)});
  const std::vector<unsigned char> with_optional = test::assemble(sections, 1, 3);
  const format::TreeView v = format::parse_tree(with_optional, "scene.kdt");
  CHECK(v.nodes.size() == 7);
  CHECK(v.triangles.size() == 4);
  CHECK(std::memcmp(v.triangles.data(), tree.triangles.data(), 4 * sizeof(format::TriangleRecord)) == 0);

  sections[1].flags = 0;
  CHECK(rejection(test::assemble(sections, 1, 3)) ==
        "scene.kdt: section 1 (unknown kind 99): unknown required section (written by a newer kdt?); "
        "this reader cannot use the file");
}

TEST_CASE("directory defects with valid checksums", "[format][defects]") {
  const std::vector<unsigned char> good = format::serialize_tree(test::fixed_tree());
  auto damaged = [&](const std::function<void(std::vector<format::SectionEntry>&)>& change) {
    std::vector<unsigned char> file = good;
    auto dir = test::directory_of(file);
    change(dir);
    test::reseal(file, dir);
    return rejection(file);
  };
  CHECK(damaged([](auto&) {}) == "accepted");
  CHECK_THAT(damaged([](auto& d) { d[1].offset += 4; }),
             StartsWith("scene.kdt: section NODES: offset") && Contains("not 64-byte aligned"));
  CHECK_THAT(damaged([](auto& d) { d[3].size += 96 * 1000; }),
             StartsWith("scene.kdt: section TRIANGLES:") && Contains("run past the end of the file"));
  CHECK_THAT(damaged([](auto& d) { d[3].offset = ~uint64_t(63); }),
             StartsWith("scene.kdt: section TRIANGLES:") && Contains("run past the end of the file"));
  CHECK_THAT(damaged([](auto& d) { d[2].offset = d[1].offset; }),
             StartsWith("scene.kdt: section") && Contains("overlaps section"));
  CHECK_THAT(damaged([](auto& d) { d[0].offset = 0; }),
             StartsWith("scene.kdt: section SCENE: offset 0 overlaps the header or directory"));
  CHECK_THAT(damaged([](auto& d) { d[1].size -= 4; }),
             StartsWith("scene.kdt: section NODES: size") && Contains("not a multiple of its 8-byte element"));
  CHECK_THAT(damaged([](auto& d) { d[0].size = 32; }),
             StartsWith("scene.kdt: section SCENE: size 32 bytes, expected 64"));
  CHECK_THAT(damaged([](auto& d) { d[3].kind = uint32_t(format::SectionKind::kNodes); }),
             StartsWith("scene.kdt: section NODES: present 2 times"));
  CHECK_THAT(damaged([](auto& d) { d[2].kind = 77; d[2].flags = format::kSectionOptional; }),
             StartsWith("scene.kdt: section LEAF_REFS: missing (required)"));
}

TEST_CASE("header defects", "[format][defects]") {
  const std::vector<unsigned char> good = format::serialize_tree(test::fixed_tree());
  std::vector<unsigned char> file = good;
  file[0] = 'X';
  CHECK(rejection(file) == "scene.kdt: header: not a .kdt file (bad magic)");
  file = good;
  file[20] ^= 1;  // file_size
  CHECK(rejection(file) == "scene.kdt: header: checksum mismatch (damaged header)");
  file = good;
  file.push_back(0);
  CHECK_THAT(rejection(file), StartsWith("scene.kdt: header: the file is"));
  CHECK_THAT(rejection(std::vector<unsigned char>(10, 0)),
             StartsWith("scene.kdt: header: file is 10 bytes, shorter than the 64-byte header"));
  file = good;
  file[64 + 8] ^= 1;  // first directory entry's offset
  CHECK(rejection(file) == "scene.kdt: directory: checksum mismatch");
  file = good;
  file[good.size() - 1] ^= 1;  // last section's data
  CHECK_THAT(rejection(file), Contains("checksum mismatch (damaged data)"));
}

TEST_CASE("MappedTree::open names the file for unreadable paths", "[format][defects]") {
  test::TempDir dir;
  CHECK_THROWS_WITH(format::MappedTree::open(dir.file("missing.kdt")),
                    StartsWith(dir.file("missing.kdt") + ": cannot open"));
  CHECK_THROWS_WITH(format::MappedTree::open(dir.path.string()), Contains("is a directory"));
  { std::ofstream(dir.file("empty.kdt")); }
  CHECK_THROWS_WITH(format::MappedTree::open(dir.file("empty.kdt")),
                    StartsWith(dir.file("empty.kdt") + ": header: file is 0 bytes"));
  const auto results = format::MappedTree::validate_all(dir.file("missing.kdt"));
  REQUIRE(results.size() == 1);
  CHECK_FALSE(results[0].passed);
}
