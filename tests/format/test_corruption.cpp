// Damaged files: every truncation and random byte flips are rejected with FormatError or, when
// accepted, decode to a tree whose walk stays inside the arrays (ASan/UBSan watch the rest).
#include <catch2/catch.hpp>
#include <map>
#include <random>

#include "file_assembly.h"
#include "format/kdt_file.h"
#include "format/tree_stats.h"
#include "safe_walk.h"
#include "synthetic_tree.h"

using namespace kdt;
using Catch::Matchers::Contains;

namespace {

// Copies into a fresh vector: operator new[] gives the 16-byte alignment parse_tree asks for.
std::vector<unsigned char> prefix(const std::vector<unsigned char>& file, size_t n) {
  return {file.begin(), file.begin() + std::ptrdiff_t(n)};
}

format::TreeData small_tree() {
  test::SyntheticOptions opt;
  opt.triangles = 6;
  opt.max_depth = 3;
  return test::synthetic_tree(4, opt);
}

}  // namespace

TEST_CASE("a file cut at any offset is rejected", "[format][corruption]") {
  const std::vector<unsigned char> file = format::serialize_tree(small_tree());
  REQUIRE_NOTHROW(format::parse_tree(file, "small.kdt"));
  size_t rejected = 0;
  for (size_t n = 0; n < file.size(); ++n) {
    const std::vector<unsigned char> cut = prefix(file, n);
    try {
      format::parse_tree(cut, "small.kdt");
    } catch (const format::FormatError& e) {
      ++rejected;
      if (std::string(e.what()).rfind("small.kdt: ", 0) != 0) FAIL("message without the file: " << e.what());
    }
  }
  CHECK(rejected == file.size());
}

TEST_CASE("a file with a few random bytes flipped is rejected or decodes safely", "[format][corruption]") {
  const std::vector<unsigned char> file = format::serialize_tree(small_tree());
  std::mt19937 rng(12345);
  size_t rejected = 0, accepted = 0, unsafe = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<unsigned char> damaged = file;
    const int flips = 1 + int(rng() % 3);
    for (int f = 0; f < flips; ++f) damaged[rng() % damaged.size()] ^= uint8_t(1 + rng() % 255);
    try {
      const format::TreeView v = format::parse_tree(damaged, "flipped.kdt");
      ++accepted;  // e.g. a flip in the padding between sections, which no checksum covers
      unsafe += !test::walk_stays_in_range(v);
      (void)format::compute_stats(v, 1.0f, 1.5f);
    } catch (const format::FormatError&) {
      ++rejected;
    }
  }
  CHECK(unsafe == 0);
  CHECK(rejected > 2500);  // the checksums catch nearly every flip
  INFO("accepted " << accepted);
}

// Flips inside the sections with every checksum recomputed: only the deep checks stand between
// the damage and the tracer.
TEST_CASE("resealed random damage to the sections is rejected or decodes safely", "[format][corruption]") {
  for (uint32_t seed : {4u, 5u}) {
    test::SyntheticOptions opt;
    opt.triangles = 12;
    opt.max_depth = 4;
    const std::vector<unsigned char> file = format::serialize_tree(test::synthetic_tree(seed, opt));
    const std::vector<format::SectionEntry> dir = test::directory_of(file);
    std::mt19937 rng(seed);
    size_t rejected = 0, accepted = 0, unsafe = 0;
    for (int trial = 0; trial < 2000; ++trial) {
      std::vector<unsigned char> damaged = file;
      const format::SectionEntry& e = dir[rng() % dir.size()];
      if (e.size == 0) continue;
      const int flips = 1 + int(rng() % 2);
      for (int f = 0; f < flips; ++f) {
        // Flip single bits half of the time, random bytes otherwise.
        const size_t at = e.offset + rng() % e.size;
        damaged[at] ^= rng() % 2 ? uint8_t(1u << (rng() % 8)) : uint8_t(1 + rng() % 255);
      }
      test::reseal(damaged);
      try {
        const format::TreeView v = format::parse_tree(damaged, "resealed.kdt");
        ++accepted;
        unsafe += !test::walk_stays_in_range(v);
        (void)format::compute_stats(v, 1.0f, 1.5f);
      } catch (const format::FormatError& err) {
        ++rejected;
        if (std::string(err.what()).find("resealed.kdt: section ") != 0) FAIL("message without section: " << err.what());
      }
    }
    CHECK(unsafe == 0);
    CHECK(rejected > 0);
    CHECK(accepted > 0);  // flips in float mantissas and the optional statistics are harmless
  }
}

TEST_CASE("random byte strings never get past the reader unsafely", "[format][corruption]") {
  std::mt19937 rng(99);
  const std::vector<unsigned char> valid = format::serialize_tree(small_tree());
  for (int trial = 0; trial < 500; ++trial) {
    // Valid header and directory with random rest, or entirely random bytes.
    std::vector<unsigned char> bytes(rng() % 2048);
    for (auto& b : bytes) b = uint8_t(rng());
    if (trial % 2 && bytes.size() > 64) std::copy(valid.begin(), valid.begin() + 64, bytes.begin());
    CHECK_THROWS_AS(format::parse_tree(bytes, "noise.kdt"), format::FormatError);
  }
}

TEST_CASE("validate_tree reports every check and flags the damaged one", "[format][corruption]") {
  std::vector<unsigned char> file = format::serialize_tree(small_tree());
  const auto all_pass = format::validate_tree(file, "ok.kdt");
  REQUIRE(all_pass.size() >= 15);
  for (const auto& r : all_pass) CHECK(r.passed);

  const auto dir = test::directory_of(file);
  file[dir[2].offset] ^= 0xFF;  // LEAF_REFS, checksum left stale
  const auto results = format::validate_tree(file, "bad.kdt");
  CHECK(results.size() == all_pass.size());
  std::map<std::string, std::string> failed;
  for (const auto& r : results)
    if (!r.passed) failed[r.name] = r.detail;
  // The stale checksum, and the damaged reference (now >= 6), which the deep check reports too.
  REQUIRE(failed.size() == 2);
  CHECK_THAT(failed["section checksums"], Contains("section LEAF_REFS: checksum mismatch"));
  CHECK_THAT(failed["references"], Contains("section LEAF_REFS: reference 0"));
}
