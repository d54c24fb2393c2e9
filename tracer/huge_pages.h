// Memory for the large arrays the tracers build before tracing (node lines, leaf blocks): 2 MB
// aligned and, where the system allows it (transparent huge pages in madvise mode), on 2 MB
// pages. Rays hit these arrays at random: on 4 KB pages the dragon's 151 MB of leaf blocks took
// 38,000 page faults to touch and its node lines missed the TLB.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <memory>

namespace kdt::tracer {

struct FreeHugePages {
  void operator()(void* p) const { std::free(p); }
};

// At least BYTES bytes, not initialised; throws std::bad_alloc.
void* allocate_huge_pages(size_t bytes);

}  // namespace kdt::tracer
