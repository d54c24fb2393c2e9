// write_tree with a TriangleSource: records made a chunk at a time, never held whole. The file must
// be byte for byte the one write_tree writes from the same records held in memory, across chunk
// boundaries; a source that changes its records between the two passes, or makes a non-finite
// one, is refused and leaves no file.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "file_assembly.h"
#include "format/kdt_file.h"
#include "synthetic_tree.h"

using namespace kdt;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

std::vector<unsigned char> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A synthetic tree with COUNT records (more than a chunk): its own records, then copies of them
// with a coordinate nudged per record, so that every chunk's bytes differ.
format::TreeData tree_with_records(uint32_t count) {
  format::TreeData t = test::synthetic_tree(7);
  const size_t own = t.triangles.size();
  for (uint32_t i = uint32_t(own); i < count; ++i) {
    format::TriangleRecord r = t.triangles[i % own];
    r.v0[0] += float(i) * 1e-3f;
    t.triangles.push_back(r);
    if (!t.face_ids.empty()) t.face_ids.push_back(i);
  }
  t.scene.triangle_count = count;
  t.scene.mesh_face_count = std::max(t.scene.mesh_face_count, count);
  return t;
}

// TREE without its records, and a source that gives them back.
struct Split {
  format::TreeData rest;
  std::vector<format::TriangleRecord> records;
  format::TriangleSource source() const {
    return [this](uint64_t first, std::span<format::TriangleRecord> out) {
      std::copy_n(records.begin() + std::ptrdiff_t(first), out.size(), out.begin());
    };
  }
};

Split split_records(format::TreeData tree) {
  Split s;
  s.records = std::move(tree.triangles);
  tree.triangles.clear();
  s.rest = std::move(tree);
  return s;
}

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  return names;
}

}  // namespace

TEST_CASE("a tree written from a record source is the tree written from its records", "[format][writer]") {
  test::TempDir dir;
  for (const uint32_t count : {40u, 65536u, 65537u, 200003u}) {
    INFO(count << " records");
    const format::TreeData whole = count == 40 ? test::synthetic_tree(7) : tree_with_records(count);
    REQUIRE(whole.triangles.size() == count);
    const std::string held = dir.file("held.kdt"), streamed = dir.file("streamed.kdt");
    format::write_tree(held, whole);
    const Split split = split_records(whole);
    format::write_tree(streamed, split.rest, split.source());
    const bool same_bytes = file_bytes(streamed) == file_bytes(held);  // Catch would print both files
    CHECK(same_bytes);
    CHECK(format::MappedTree::open(streamed).view().triangles.size() == count);
  }
}

TEST_CASE("a record source that changes its records or makes a non-finite one writes nothing", "[format][writer]") {
  test::TempDir dir;
  const Split split = split_records(tree_with_records(150000));
  const std::string path = dir.file("out.kdt");

  SECTION("records that differ on the second pass") {
    int pass = 0;
    const format::TriangleSource changing = [&](uint64_t first, std::span<format::TriangleRecord> out) {
      if (first == 0) ++pass;
      std::copy_n(split.records.begin() + std::ptrdiff_t(first), out.size(), out.begin());
      if (pass == 2 && first > 0) out[0].normal[1] += 1.0f;  // a later chunk, the second time only
    };
    CHECK_THROWS_WITH(format::write_tree(path, split.rest, changing),
                      Contains(path) && Contains("changed between the check and the write"));
    CHECK(pass == 2);
  }
  SECTION("a non-finite record, named by its index") {
    const format::TriangleSource bad = [&](uint64_t first, std::span<format::TriangleRecord> out) {
      std::copy_n(split.records.begin() + std::ptrdiff_t(first), out.size(), out.begin());
      for (size_t k = 0; k < out.size(); ++k)
        if (first + k == 70001) out[k].edge[1][2] = std::nanf("");
    };
    CHECK_THROWS_WITH(format::write_tree(path, split.rest, bad),
                      Contains(path) && Contains("record 70001 has a non-finite value"));
  }
  SECTION("a tree that holds records of its own as well") {
    CHECK_THROWS_WITH(format::write_tree(path, tree_with_records(100), split.source()), Contains(path));
  }
  CHECK(names_in(dir.path).empty());
}
