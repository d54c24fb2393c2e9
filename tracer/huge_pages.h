// Memory for the large arrays the tracers build before tracing (node lines, leaf blocks): where
// they are large, 2 MB aligned and, where the system allows it (transparent huge pages in madvise
// mode), on 2 MB pages. On 4 KB pages the first touch of the dragon's 151 MB of leaf blocks took
// 38,000 page faults; and rays read both arrays at random, across many pages.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <memory>

namespace kdt::tracer {

struct FreeHugePages {
  void operator()(void* p) const { std::free(p); }
};

// At least BYTES bytes, not initialised, 64-byte aligned (2 MB aligned, on 2 MB pages, from 2 MB
// up); throws std::bad_alloc.
void* allocate_huge_pages(size_t bytes);

}  // namespace kdt::tracer
