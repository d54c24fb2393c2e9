#include "format/checksum.h"

// Header-only use of xxHash: the library's code is compiled into this one file.
#define XXH_INLINE_ALL
#include <xxhash.h>

namespace kdt::format {

uint64_t checksum(const void* data, size_t size) {
  // XXH3 accepts a null pointer only with size 0; an empty std::vector may hand us one.
  static const unsigned char kEmpty = 0;
  return XXH3_64bits(size == 0 ? &kEmpty : data, size);
}

}  // namespace kdt::format
