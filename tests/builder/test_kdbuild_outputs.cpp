// kdbuild's output path as a user gives it (a device, a symlink, a directory, a FIFO, the mesh
// itself, a stale temporary beside it) and its cost options, refused before the mesh is read.
#include <catch2/catch.hpp>

#if defined(KDBUILD_PATH)
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <string>
#include <thread>
#include <utility>

#include "builder/build.h"
#include "format/kdt_file.h"
#include "output_helpers.h"
#include "run_tool.h"
#include "temp_dir.h"

namespace {

namespace fs = std::filesystem;
using Run = kdt::test::ToolRun;

Run run_kdbuild(const std::string& args) { return kdt::test::run_tool(KDBUILD_PATH, args); }

const char* const kTriangles = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n";

}  // namespace

TEST_CASE("kdbuild -o /dev/null writes in place, -o a symlink replaces its target and keeps the link", "[builder][cli][outputs]") {
  const kdt::test::TempDir dir;
  const std::string mesh = dir.file("two.obj");
  std::ofstream(mesh) << kTriangles;

  REQUIRE(kdt::test::is_char_device("/dev/null"));
  Run r = run_kdbuild(mesh + " -o /dev/null -q");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(kdt::test::is_char_device("/dev/null"));

  const std::string target = dir.file("real.kdt"), link = dir.file("link.kdt");
  std::ofstream(target) << "old";
  fs::create_symlink("real.kdt", link);
  r = run_kdbuild(mesh + " -o " + link + " -q");
  CHECK(r.exit_code == 0);
  CHECK(fs::is_symlink(link));
  CHECK(kdt::format::MappedTree::open(target).view().triangles.size() == 2);
  CHECK(kdt::test::names_in(dir.path) == std::vector<std::string>{"link.kdt", "real.kdt", "two.obj"});
}

TEST_CASE("kdbuild -o a directory or a FIFO: refused, left as they were", "[builder][cli][outputs]") {
  const kdt::test::TempDir dir;
  const std::string mesh = dir.file("two.obj");
  std::ofstream(mesh) << kTriangles;
  const std::string folder = dir.file("folder.kdt"), fifo = dir.file("fifo.kdt");
  fs::create_directories(folder);
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  for (const std::string& out : {folder, fifo}) {
    const Run r = kdt::test::run_tool("timeout -k 5 60 " + std::string(KDBUILD_PATH), mesh + " -o " + out + " -q");
    INFO(r.output);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find(out + ": is a") != std::string::npos);
  }
  CHECK(fs::is_directory(folder));
  CHECK(kdt::test::is_fifo(fifo));
  CHECK(kdt::test::names_in(dir.path) == std::vector<std::string>{"fifo.kdt", "folder.kdt", "two.obj"});
}

TEST_CASE("kdbuild -o the input mesh (by name, symlink or hard link): refused, the mesh unchanged", "[builder][cli][outputs]") {
  const kdt::test::TempDir dir;
  const std::string mesh = dir.file("two.obj"), link = dir.file("link.obj"), hard = dir.file("hard.obj");
  std::ofstream(mesh) << kTriangles;
  fs::create_symlink(mesh, link);
  fs::create_hard_link(mesh, hard);
  for (const std::string& out : {mesh, link, hard}) {
    const Run r = run_kdbuild(mesh + " -o " + out + " -q");
    INFO(r.output);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find(out + ": is the input mesh") != std::string::npos);
    CHECK(kdt::test::contents_of(mesh) == kTriangles);
  }
  CHECK(fs::is_symlink(link));
}

TEST_CASE("kdbuild removes the temporary file a killed run left, not a running one's", "[builder][cli][outputs]") {
  const kdt::test::TempDir dir;
  const std::string mesh = dir.file("two.obj"), out = dir.file("out.kdt");
  std::ofstream(mesh) << kTriangles;
  const std::string dead = out + ".tmp." + std::to_string(kdt::test::dead_pid()), live = out + ".tmp.1";
  std::ofstream(dead) << "partial";
  std::ofstream(live) << "partial";
  const Run r = run_kdbuild(mesh + " -o " + out + " -q");
  CHECK(r.exit_code == 0);
  CHECK_FALSE(fs::exists(dead));
  CHECK(fs::exists(live));
}

TEST_CASE("kdbuild refuses NaN, infinite, zero and negative costs before reading the mesh", "[builder][cli][outputs]") {
  const kdt::test::TempDir dir;
  const std::string missing = dir.file("missing.obj"), out = dir.file("out.kdt");
  const struct {
    const char* args;
    const char* message;
  } cases[] = {
      {"--traversal-cost nan", "--traversal-cost: must be a positive number, got nan"},
      {"--traversal-cost 0", "--traversal-cost: must be a positive number, got 0"},
      {"--intersection-cost inf", "--intersection-cost: must be a positive number, got inf"},
      {"--intersection-cost=-1", "--intersection-cost: must be a positive number, got -1"},
      {"--empty-bonus nan", "--empty-bonus: must be a number from 0 to 1, got nan"},
      {"--empty-bonus 1.5", "--empty-bonus: must be a number from 0 to 1, got 1.5"},
      {"--max-depth 300", "--max-depth: must be a whole number from -1 to 255, got 300"},
      {"--binned-above=-1", "--binned-above: must be a whole number from 0 to 4294967295, got -1"},
      {"--threads=-2", "--threads: must be a whole number, 0 or more, got -2"},
  };
  for (const auto& c : cases) {
    const Run r = run_kdbuild(missing + " -o " + out + " " + c.args);
    INFO(c.args << ": " << r.output);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find(c.message) != std::string::npos);
    CHECK(r.output.find("missing.obj") == std::string::npos);  // the mesh was never opened
    CHECK(r.output.find("not in range") == std::string::npos);
  }
  CHECK(kdt::test::names_in(dir.path).empty());
}

TEST_CASE("build_tree refuses non-finite and non-positive costs before any work", "[builder][outputs]") {
  kdt::builder::TriangleSoup soup;
  soup.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  soup.triangles = {{0, 1, 2}};
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (const auto& [field, value] : std::initializer_list<std::pair<int, float>>{
           {0, nan}, {0, -1.0f}, {1, inf}, {1, 0.0f}, {2, nan}, {2, 2.0f}}) {
    kdt::builder::BuildOptions options;
    bool progressed = false;
    options.progress = [&](double) { progressed = true; };
    (field == 0 ? options.traversal_cost : field == 1 ? options.intersection_cost : options.empty_bonus) = value;
    INFO("field " << field << " = " << value);
    CHECK_THROWS_WITH(kdt::builder::build_tree(soup, options), Catch::Contains("BuildOptions::") && Catch::Contains("must be"));
    CHECK_FALSE(progressed);
  }
}

TEST_CASE("kdbuild records the threads that can run, not the number asked for", "[builder][cli][outputs]") {
  const kdt::test::TempDir dir;
  const std::string mesh = dir.file("two.obj"), out = dir.file("out.kdt");
  std::ofstream(mesh) << kTriangles;
  const Run r = run_kdbuild(mesh + " -o " + out + " -q --threads 100000");
  REQUIRE(r.exit_code == 0);
  const auto tree = kdt::format::MappedTree::open(out);
  REQUIRE(tree.view().build_info != nullptr);
  CHECK(tree.view().build_info->threads >= 1);
  CHECK(tree.view().build_info->threads <= std::max(1u, std::thread::hardware_concurrency()));
}
TEST_CASE("kdbuild --ropes writes the ROPES section, without it the file has none", "[builder][cli][outputs][ropes]") {
  const kdt::test::TempDir dir;
  const std::string mesh = dir.file("two.obj");
  std::ofstream(mesh) << kTriangles;
  Run r = run_kdbuild(mesh + " -o " + dir.file("ropes.kdt") + " -q --reproducible --ropes");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto roped = kdt::format::MappedTree::open(dir.file("ropes.kdt"));
  CHECK(roped.view().has_ropes());
  CHECK(roped.header().version_minor == 2);
  r = run_kdbuild(mesh + " -o " + dir.file("plain.kdt") + " -q --reproducible");
  REQUIRE(r.exit_code == 0);
  const auto plain = kdt::format::MappedTree::open(dir.file("plain.kdt"));
  CHECK_FALSE(plain.view().has_ropes());
  CHECK(plain.header().version_minor == 1);
  CHECK(plain.view().nodes.size() == roped.view().nodes.size());
}

#endif
