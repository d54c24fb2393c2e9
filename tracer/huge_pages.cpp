#include "tracer/huge_pages.h"

#include <sys/mman.h>

#include <new>

namespace kdt::tracer {

void* allocate_huge_pages(size_t bytes) {
  constexpr size_t kHugePage = size_t(2) << 20, kLine = 64;
  if (bytes < kHugePage) {  // a small tree's arrays: cache-line aligned, no 2 MB of padding
    void* memory = std::aligned_alloc(kLine, bytes == 0 ? kLine : (bytes + kLine - 1) / kLine * kLine);
    if (!memory) throw std::bad_alloc();
    return memory;
  }
  const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* memory = std::aligned_alloc(kHugePage, rounded);
  if (!memory) throw std::bad_alloc();
#if defined(MADV_HUGEPAGE)
  madvise(memory, rounded, MADV_HUGEPAGE);  // a hint: without it, 4 KB pages
#endif
  return memory;
}

}  // namespace kdt::tracer
