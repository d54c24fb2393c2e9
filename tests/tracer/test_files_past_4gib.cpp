// Files larger than 4 GiB (spec/FORMAT.md, "Size limits"): the spot's tree with its last section
// moved past 2^32 bytes (a sparse file: the gap is a hole, so the test writes a few MB), opened by
// the reader and traced by the CPU back end, must give the bits of the same tree in a small file.
// Where the file system has no holes (the file would take 4 GiB of disk), the test says so and
// stops.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "builder/build.h"
#include "format/checksum.h"
#include "format/kdt_file.h"
#include "temp_dir.h"
#include "test_meshes.h"
#include "test_rays.h"
#include "trace_helpers.h"

using namespace kdt;

namespace {

bool write_at(int fd, const unsigned char* data, size_t size, uint64_t offset) {
  while (size > 0) {
    const ssize_t n = ::pwrite(fd, data, size, off_t(offset));
    if (n <= 0) return false;
    data += n;
    size -= size_t(n);
    offset += uint64_t(n);
  }
  return true;
}

}  // namespace

TEST_CASE("a file past 4 GiB: a section beyond 2^32 bytes is read and traced as in a small file", "[tracer][format]") {
  const builder::TriangleSoup soup = test::load_sample("spot.ply");
  const format::TreeData tree = builder::build_tree(soup, builder::BuildOptions{});
  std::vector<unsigned char> bytes = format::serialize_tree(tree);

  // The section that ends the file goes to the first 64-byte boundary past 4 GiB + 1 MiB.
  format::FileHeader header;
  std::memcpy(&header, bytes.data(), sizeof header);
  std::vector<format::SectionEntry> dir(header.section_count);
  std::memcpy(dir.data(), bytes.data() + header.directory_offset, dir.size() * sizeof(format::SectionEntry));
  const auto last = std::max_element(dir.begin(), dir.end(), [](const auto& a, const auto& b) { return a.offset < b.offset; });
  REQUIRE(last->offset + last->size == bytes.size());
  const uint64_t moved_to = (uint64_t(1) << 32) + (uint64_t(1) << 20);
  const std::vector<unsigned char> section(bytes.begin() + ptrdiff_t(last->offset), bytes.end());
  bytes.resize(size_t(last->offset));
  last->offset = moved_to;
  std::memcpy(bytes.data() + header.directory_offset, dir.data(), dir.size() * sizeof(format::SectionEntry));
  header.directory_checksum = format::checksum(bytes.data() + header.directory_offset, dir.size() * sizeof(format::SectionEntry));
  header.file_size = moved_to + section.size();
  header.header_checksum = format::checksum(&header, 56);
  std::memcpy(bytes.data(), &header, sizeof header);

  test::TempDir dir_on_disk;
  const std::string path = dir_on_disk.file("past-4gib.kdt");
  const int fd = ::open(path.c_str(), O_CREAT | O_TRUNC | O_WRONLY, 0644);
  REQUIRE(fd >= 0);
  const bool written = write_at(fd, bytes.data(), bytes.size(), 0) && write_at(fd, section.data(), section.size(), moved_to);
  struct stat st {};
  ::fstat(fd, &st);
  ::close(fd);
  if (!written || uint64_t(st.st_blocks) * 512 > (uint64_t(1) << 30)) {
    WARN("skipped: " << (written ? "the file system stores no holes (the file took "
                                 : "could not write the sparse file (")
                     << uint64_t(st.st_blocks) * 512 << " bytes on disk)");
    return;
  }
  REQUIRE(uint64_t(st.st_size) > (uint64_t(1) << 32));

  const format::MappedTree mapped = format::MappedTree::open(path);
  CHECK(mapped.file_size() == header.file_size);
  const format::TreeView& big = mapped.view();
  const format::TreeView small = format::view_of(tree);
  REQUIRE(big.nodes.size() == small.nodes.size());
  REQUIRE(big.triangles.size() == small.triangles.size());
  CHECK(std::memcmp(big.nodes.data(), small.nodes.data(), small.nodes.size_bytes()) == 0);
  CHECK(std::memcmp(big.triangles.data(), small.triangles.data(), small.triangles.size_bytes()) == 0);

  // The moved section really is read from past 4 GiB, and the trace is the small file's.
  bool any_past = false;
  for (const auto& e : mapped.sections()) any_past = any_past || e.offset > (uint64_t(1) << 32);
  CHECK(any_past);
  const std::vector<tracer::Ray> rays = test::rays_from_outside(tree.scene, 20000, 11);
  std::vector<tracer::Hit> from_big(rays.size()), from_small(rays.size());
  tracer::trace_cpu(tracer::prepare_cpu_tree(tracer::ref_of(big)), rays, from_big, tracer::Query::kClosest, 0);
  tracer::trace_cpu(tracer::prepare_cpu_tree(tracer::ref_of(small)), rays, from_small, tracer::Query::kClosest, 0);
  CHECK(test::differing_hits(from_big, from_small) == 0);
  size_t hits = 0;
  for (const auto& h : from_big) hits += h.prim != tracer::kNoHit;
  CHECK(hits > rays.size() / 10);  // the rays do meet the mesh
}
