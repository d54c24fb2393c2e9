#include "tracer/huge_pages.h"

#include <sys/mman.h>

#include <new>

namespace kdt::tracer {

void* allocate_huge_pages(size_t bytes) {
  constexpr size_t kHugePage = size_t(2) << 20;
  const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* memory = std::aligned_alloc(kHugePage, rounded == 0 ? kHugePage : rounded);
  if (!memory) throw std::bad_alloc();
#if defined(MADV_HUGEPAGE)
  madvise(memory, rounded, MADV_HUGEPAGE);  // a hint: without it, 4 KB pages
#endif
  return memory;
}

}  // namespace kdt::tracer
