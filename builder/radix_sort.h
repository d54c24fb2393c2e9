// A least-significant-digit radix sort of 64-bit keys, for the events of the sweep's subtree
// roots (builder/sweep_build.cpp): bytes on which all keys agree are skipped, and a node's keys
// agree on most (its local indices are small, its positions close), so a node's list sorts in a
// few passes; twice as fast there as Boost's spreadsort, which it replaced (bench/LOG.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

namespace kdt::builder {

// Sorts KEYS[0, N) ascending; SCRATCH is resized to N.
inline void radix_sort(uint64_t* keys, size_t n, std::vector<uint64_t>& scratch) {
  if (n < 2) return;
  uint32_t count[8][256] = {};
  for (size_t i = 0; i < n; ++i)
    for (int d = 0; d < 8; ++d) ++count[d][(keys[i] >> (8 * d)) & 255];
  scratch.resize(n);
  uint64_t* from = keys;
  uint64_t* to = scratch.data();
  for (int d = 0; d < 8; ++d) {
    if (count[d][(keys[0] >> (8 * d)) & 255] == n) continue;  // every key has this byte
    uint32_t next[256];
    uint32_t sum = 0;
    for (int b = 0; b < 256; ++b) next[b] = sum, sum += count[d][b];
    for (size_t i = 0; i < n; ++i) to[next[(from[i] >> (8 * d)) & 255]++] = from[i];
    std::swap(from, to);
  }
  if (from != keys) std::memcpy(keys, from, n * sizeof(uint64_t));
}

}  // namespace kdt::builder
