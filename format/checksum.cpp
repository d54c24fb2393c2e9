#include "format/checksum.h"

#include <new>

// Header-only use of xxHash: the library's code is compiled into this one file.
#define XXH_INLINE_ALL
#include <xxhash.h>

namespace kdt::format {

uint64_t checksum(const void* data, size_t size) {
  // XXH3 accepts a null pointer only with size 0; an empty std::vector may hand us one.
  static const unsigned char kEmpty = 0;
  return XXH3_64bits(size == 0 ? &kEmpty : data, size);
}

ChecksumStream::ChecksumStream() : state_(XXH3_createState()) {
  if (!state_) throw std::bad_alloc();
  XXH3_64bits_reset(static_cast<XXH3_state_t*>(state_));
}

ChecksumStream::~ChecksumStream() { XXH3_freeState(static_cast<XXH3_state_t*>(state_)); }

void ChecksumStream::update(const void* data, size_t size) {
  if (size) XXH3_64bits_update(static_cast<XXH3_state_t*>(state_), data, size);
}

uint64_t ChecksumStream::digest() const { return XXH3_64bits_digest(static_cast<const XXH3_state_t*>(state_)); }

}  // namespace kdt::format
