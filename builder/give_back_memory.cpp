// builder/give_back_memory.h: glibc's malloc_trim and POSIX madvise; nothing elsewhere.
#include "builder/give_back_memory.h"

#include <cstdlib>  // defines __GLIBC__ where glibc is the C library

#if defined(__GLIBC__)
#include <malloc.h>
#endif
#if defined(__unix__)
#include <sys/mman.h>
#include <unistd.h>
#endif

#include <cstdint>

namespace kdt::builder {

void give_back_free_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

void give_back_pages(const void* data, size_t bytes) {
#if defined(__unix__)
  const uintptr_t page = uintptr_t(sysconf(_SC_PAGESIZE));
  const uintptr_t first = (uintptr_t(data) + page - 1) / page * page;
  const uintptr_t end = (uintptr_t(data) + bytes) / page * page;
  if (end > first) madvise(reinterpret_cast<void*>(first), end - first, MADV_DONTNEED);
#else
  (void)data, (void)bytes;
#endif
}

}  // namespace kdt::builder
