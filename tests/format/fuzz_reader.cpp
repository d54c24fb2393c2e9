// libFuzzer target: any byte string given to the reader is rejected with FormatError or accepted
// as a tree whose every node, leaf range and reference stays inside its arrays.
// Built from format/ sources only (scripts/fuzz-reader, or -DKDT_FUZZ=ON with clang).
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "format/checksum.h"
#include "format/kdt_file.h"
#include "format/tree_stats.h"
#include "safe_walk.h"

namespace {

void require(bool ok) {
  if (!ok) std::abort();  // libFuzzer reports the input that got here
}

// Recomputes every checksum the input's own directory allows, so that mutations reach the deep
// checks instead of dying at a checksum. Must itself be safe on any bytes.
void reseal(unsigned char* file, size_t size) {
  using namespace kdt::format;
  if (size < sizeof(FileHeader)) return;
  FileHeader h;
  std::memcpy(&h, file, sizeof h);
  const uint64_t dir_bytes = uint64_t(h.section_count) * sizeof(SectionEntry);
  if (h.section_count > 4096 || h.directory_offset > size || dir_bytes > size - h.directory_offset) return;
  std::vector<SectionEntry> dir(h.section_count);
  if (dir_bytes) std::memcpy(dir.data(), file + h.directory_offset, dir_bytes);
  for (SectionEntry& e : dir)
    if (e.offset <= size && e.size <= size - e.offset) e.checksum = checksum(file + e.offset, e.size);
  if (dir_bytes) std::memcpy(file + h.directory_offset, dir.data(), dir_bytes);
  h.directory_checksum = checksum(dir.data(), dir_bytes);
  h.header_checksum = checksum(&h, offsetof(FileHeader, header_checksum));
  std::memcpy(file, &h, sizeof h);
}

void check_input(std::span<const unsigned char> bytes) {
  bool accepted = false;
  try {
    const kdt::format::TreeView v = kdt::format::parse_tree(bytes, "fuzz.kdt");
    accepted = true;
    require(kdt::test::walk_stays_in_range(v));
    (void)kdt::format::compute_stats(v, 1.0f, 1.5f);
  } catch (const kdt::format::FormatError&) {
  }
  // kdinfo --validate must agree with the reader: all checks pass exactly when it accepts.
  bool all_passed = true;
  for (const auto& r : kdt::format::validate_tree(bytes, "fuzz.kdt")) all_passed = all_passed && r.passed;
  require(all_passed == accepted);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The reader asks for a 16-byte aligned buffer, as a mapping is; libFuzzer's is not always.
  std::unique_ptr<unsigned char[]> copy(new unsigned char[size ? size : 1]);
  if (size) std::memcpy(copy.get(), data, size);
  check_input({copy.get(), size});
  reseal(copy.get(), size);
  check_input({copy.get(), size});
  return 0;
}
