// The checksum of the format: XXH3-64 (seed 0) of a byte range, as stored in the header, the
// directory and each section entry.
#pragma once

#include <cstddef>
#include <cstdint>

namespace kdt::format {

uint64_t checksum(const void* data, size_t size);

// The same checksum of bytes given in pieces: after update(A), update(B), digest() is
// checksum(A followed by B).
class ChecksumStream {
 public:
  ChecksumStream();
  ~ChecksumStream();
  ChecksumStream(const ChecksumStream&) = delete;
  ChecksumStream& operator=(const ChecksumStream&) = delete;
  void update(const void* data, size_t size);
  uint64_t digest() const;

 private:
  void* state_;  // XXH3_state_t, kept out of this header
};

}  // namespace kdt::format
