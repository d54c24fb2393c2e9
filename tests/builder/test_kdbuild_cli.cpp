// kdbuild as a user runs it: exit codes, messages naming the file, no output file on error.
#include <catch2/catch.hpp>

#if defined(KDBUILD_PATH)
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "run_tool.h"
#include "test_meshes.h"

namespace {

using Run = kdt::test::ToolRun;

Run run_kdbuild(const std::string& args) { return kdt::test::run_tool(KDBUILD_PATH, args); }

}  // namespace

TEST_CASE("kdbuild: errors exit 1, name the file, and leave no output", "[builder][cli]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("kdt_cli_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string out = (dir / "out.kdt").string();

  const std::string missing = (dir / "missing.obj").string();
  Run r = run_kdbuild(missing + " -o " + out);
  CHECK(r.exit_code == 1);
  CHECK(r.output.find(missing) != std::string::npos);
  CHECK(!fs::exists(out));

  const std::string good_obj = (dir / "good.obj").string();
  std::ofstream(good_obj) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const std::string degenerate = (dir / "flat.obj").string();
  std::ofstream(degenerate) << "v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\n";
  r = run_kdbuild(degenerate + " -o " + out);
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("zero area") != std::string::npos);
  CHECK(!fs::exists(out));

  // Unwritable output: an error naming it, exit 1.
  const std::string bad_out = (dir / "no_such_dir" / "x.kdt").string();
  r = run_kdbuild(good_obj + " -o " + bad_out);
  CHECK(r.exit_code == 1);
  CHECK(r.output.find(bad_out) != std::string::npos);

  // A good build: exit 0, the file, the summary.
  r = run_kdbuild(kdt::test::sample_path("spot.ply") + " -o " + out + " --threads 1");
  CHECK(r.exit_code == 0);
  CHECK(fs::exists(out));
  CHECK(r.output.find("5856 triangles (0 degenerate dropped)") != std::string::npos);
  CHECK(r.output.find("SAH cost") != std::string::npos);
  fs::remove_all(dir);
}
TEST_CASE("kdbuild: the summary says where the time and memory went, phase by phase", "[builder][cli]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("kdt_phases_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string out = (dir / "spot.kdt").string();
  const Run r = run_kdbuild(kdt::test::sample_path("spot.ply") + " -o " + out);
  REQUIRE(r.exit_code == 0);
  INFO(r.output);
  // The phases in order, each "name seconds peak held", then "total seconds (the peak, N MiB, was
  // reached during NAME)".
  const std::vector<std::string> expected = {"load", "prepare", "sweep", "layout", "statistics", "write"};
  std::istringstream lines(r.output.substr(r.output.find("where the time and memory went")));
  std::string line;
  std::getline(lines, line);
  std::getline(lines, line);  // the column heads
  double sum = 0, last_peak = 0, max_peak = 0;
  std::string first_at_max;
  for (const std::string& name : expected) {
    REQUIRE(std::getline(lines, line));
    std::istringstream row(line);
    std::string got;
    double seconds = -1, peak = -1, held = -1;
    row >> got >> seconds >> peak >> held;
    CHECK(got == name);
    CHECK(seconds >= 0);
    CHECK(peak >= last_peak);  // a high-water mark never falls
    CHECK(held > 0);
    CHECK(held <= peak + 1);   // rounding to whole MiB
    if (peak > max_peak) {
      max_peak = peak;
      first_at_max = name;
    }
    last_peak = peak;
    sum += seconds;
  }
  REQUIRE(std::getline(lines, line));
  std::istringstream total(line);
  std::string word;
  double total_seconds = -1;
  total >> word >> total_seconds;
  CHECK(word == "total");
  CHECK(std::abs(total_seconds - sum) < 0.01);
  CHECK(line.find("was reached during " + first_at_max + ")") != std::string::npos);
  // The summary line's peak is the same high-water mark.
  const size_t at = r.output.find("peak memory ");
  REQUIRE(at != std::string::npos);
  CHECK(std::abs(std::stod(r.output.substr(at + 12)) - max_peak) <= 1.0);
  // --quiet: none of it.
  const Run quiet = run_kdbuild(kdt::test::sample_path("spot.ply") + " -o " + out + " -q");
  CHECK(quiet.exit_code == 0);
  CHECK(quiet.output.find("where the time") == std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("kdbuild --memory-limit: sizes with units, a limit too small refused, the same file", "[builder][cli][parts]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("kdt_limit_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string mesh = kdt::test::sample_path("teapot.ply");
  const std::string out = (dir / "t.kdt").string(), free_out = (dir / "free.kdt").string();
  Run r = run_kdbuild(mesh + " -o " + out + " --memory-limit 12X");
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("must be a size such as 6G or 512M") != std::string::npos);
  r = run_kdbuild(mesh + " -o " + out + " --memory-limit 0.5");  // not a byte: would read as no limit
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("must be a size such as 6G or 512M") != std::string::npos);
  r = run_kdbuild(mesh + " -o " + out + " --memory-limit 1M");
  CHECK(r.exit_code == 1);
  CHECK(r.output.find(mesh + ": a memory limit of 1 MiB is too small for this mesh") != std::string::npos);
  CHECK(!fs::exists(out));
  r = run_kdbuild(mesh + " -o " + out + " --memory-limit 0.5GiB --binned-above 0");
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("binned top levels") != std::string::npos);
  CHECK(!fs::exists(out));
  // A limit with room: the file of a build without one.
  r = run_kdbuild(mesh + " -o " + out + " --memory-limit 4g --reproducible -q");
  CHECK(r.exit_code == 0);
  REQUIRE(run_kdbuild(mesh + " -o " + free_out + " --reproducible -q").exit_code == 0);
  std::ifstream a(out, std::ios::binary), b(free_out, std::ios::binary);
  const bool same = std::string(std::istreambuf_iterator<char>(a), {}) == std::string(std::istreambuf_iterator<char>(b), {});
  CHECK(same);
  fs::remove_all(dir);
}

#endif
