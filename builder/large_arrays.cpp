// builder/large_arrays.h: POSIX mmap and Linux's MADV_HUGEPAGE; operator new elsewhere.
#include "builder/large_arrays.h"

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

#include <cstdint>

namespace kdt::builder::large_arrays {

#if defined(__linux__)
// Mapped with a huge page's slack, then trimmed so that it starts on a huge page boundary; the
// last part of a huge page stays in small pages (no page holds memory the array does not use).
void* map(size_t bytes) {
  const size_t padded = bytes + kBytes;
  void* raw = mmap(nullptr, padded, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const uintptr_t begin = uintptr_t(raw), aligned = (begin + kBytes - 1) / kBytes * kBytes;
  if (aligned > begin) munmap(raw, aligned - begin);
  const uintptr_t end = begin + padded, used_end = aligned + bytes;
  const uintptr_t page = uintptr_t(sysconf(_SC_PAGESIZE));
  const uintptr_t page_end = (used_end + page - 1) / page * page;
  if (end > page_end) munmap(reinterpret_cast<void*>(page_end), end - page_end);
  madvise(reinterpret_cast<void*>(aligned), bytes, MADV_HUGEPAGE);  // advice: failure is harmless
  return reinterpret_cast<void*>(aligned);
}

void unmap(void* data, size_t bytes) noexcept { munmap(data, bytes); }

#else
void* map(size_t bytes) { return ::operator new(bytes); }
void unmap(void* data, size_t bytes) noexcept { ::operator delete(data, bytes); }
#endif

}  // namespace kdt::builder::large_arrays
