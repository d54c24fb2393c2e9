// The checksum of the format: XXH3-64 (seed 0) of a byte range, as stored in the header, the
// directory and each section entry.
#pragma once

#include <cstddef>
#include <cstdint>

namespace kdt::format {

uint64_t checksum(const void* data, size_t size);

}  // namespace kdt::format
