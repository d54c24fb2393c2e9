// Builds in parts (builder/parts_build.cpp, BuildOptions::memory_limit): the file the same as the
// build in one go for any part size and thread count, the parts really used, the memory plan's
// choices, and a limit too small refused naming the mesh.
#include <catch2/catch.hpp>

#include <stdexcept>
#include <string>

#include "builder/build.h"
#include "file_bytes.h"
#include "synthetic_scenes.h"
#include "test_meshes.h"

namespace {

using kdt::builder::BuildOptions;
using kdt::builder::BuildReport;
using kdt::builder::TriangleSoup;

std::vector<char> file_of(const TriangleSoup& soup, uint64_t part_refs, int threads, BuildReport* report = nullptr,
                          bool robust_and_ropes = false) {
  BuildOptions options;
  options.robust = options.ropes = robust_and_ropes;
  options.binned_above = 256;  // binned top levels on the small samples too
  options.part_refs = part_refs;
  options.threads = threads;
  options.reproducible = true;
  return kdt::test::written_bytes(kdt::builder::build_tree(soup, options, report));
}

}  // namespace

TEST_CASE("builds in parts: the same file as the build in one go", "[builder][parts]") {
  const std::vector<std::pair<std::string, TriangleSoup>> meshes = {
      {"spot.ply", kdt::test::load_sample("spot.ply")},
      {"teapot.ply", kdt::test::load_sample("teapot.ply")},
      {"architectural grid", kdt::test::architectural_grid(6)},
      {"40,000 random triangles", kdt::test::random_triangles(40000, 3, 0.02f)}};
  for (const auto& [name, soup] : meshes) {
    const std::vector<char> one_go = file_of(soup, 0, 0);
    const uint64_t n = soup.triangles.size();
    for (const uint64_t part_refs : {uint64_t(300), n / 8, n / 2}) {
      for (const int threads : {1, 2}) {
        INFO(name << ": parts of " << part_refs << " references, " << threads << " threads");
        BuildReport report;
        const bool same = file_of(soup, part_refs, threads, &report) == one_go;
        CHECK(same);
        // Really in parts: several, each collected by its passes over the mesh.
        CHECK(report.parts > 1);
        CHECK(report.part_refs == part_refs);
        CHECK(report.mesh_passes >= 3);
        CHECK(report.largest_part > 0);
      }
    }
    // Parts as large as the mesh: built in one go, as without parts.
    BuildReport whole;
    const bool same = file_of(soup, n, 1, &whole) == one_go;
    CHECK(same);
    CHECK(whole.parts == 0);
  }
}

TEST_CASE("builds in parts: the same file with the robust sections and ropes", "[builder][parts]") {
  const TriangleSoup soup = kdt::test::load_sample("teapot.ply");
  BuildReport report;
  const bool same = file_of(soup, 2000, 2, &report, true) == file_of(soup, 0, 2, nullptr, true);
  CHECK(same);
  CHECK(report.parts > 1);
}

TEST_CASE("builds in parts: the memory plan", "[builder][parts]") {
  BuildOptions options;  // binned above 16,384
  const uint64_t mib = uint64_t(1) << 20, n = 10'000'000;
  const uint64_t held = 300 * mib;
  // Room for everything: in one go.
  CHECK(kdt::builder::plan_memory(64 * 1024 * mib, held, n, n / 2, options, "m").part_refs == 0);
  CHECK(kdt::builder::plan_memory(0, held, n, n / 2, options, "m").part_refs == 0);  // no limit
  // Less: parts that fit what is left, no smaller than a sixteenth of the mesh.
  const kdt::builder::MemoryPlan plan = kdt::builder::plan_memory(800 * mib, held, n, n / 2, options, "m");
  CHECK(plan.part_refs >= n / 16);
  CHECK(plan.part_refs < n);
  CHECK(held + plan.tree <= 800 * mib);
  // A limit below the mesh and its tree: refused, naming the mesh and the limit it would need.
  try {
    kdt::builder::plan_memory(500 * mib, held, n, n / 2, options, "big.ply");
    FAIL("no error");
  } catch (const kdt::builder::InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("big.ply") != std::string::npos);
    CHECK(what.find("memory limit of 500 MiB is too small") != std::string::npos);
    CHECK(what.find("give a limit of at least") != std::string::npos);
    // The limit it names is enough: rounded up, and taken.
    const size_t at = what.find("give a limit of at least ") + 25;
    const uint64_t named = std::stoull(what.substr(at)) * mib;
    CHECK_NOTHROW(kdt::builder::plan_memory(named, held, n, n / 2, options, "big.ply"));
  }
  // The robust sections count against the limit too.
  BuildOptions robust = options;
  robust.robust = true;
  CHECK(kdt::builder::plan_memory(1200 * mib, held, n, n / 2, robust, "m").tree > plan.tree);
}

TEST_CASE("builds in parts: a limit too small is refused before any work", "[builder][parts]") {
  const TriangleSoup soup = kdt::test::load_sample("teapot.ply");
  BuildOptions options;
  options.binned_above = 256;
  options.memory_limit = 1024 * 1024;  // 1 MiB: less than the process itself
  CHECK_THROWS_WITH(kdt::builder::build_tree(soup, options),
                    Catch::Contains("teapot.ply") && Catch::Contains("is too small for this mesh"));
  options.binned_above = 0;  // the exact sweep everywhere cannot be built in parts
  CHECK_THROWS_AS(kdt::builder::build_tree(soup, options), std::invalid_argument);
}
