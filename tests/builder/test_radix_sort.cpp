// builder/radix_sort.h against std::sort: random keys, keys agreeing on some bytes (as a node's
// events do, the case whose passes it skips), equal keys, and the smallest lengths.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "builder/radix_sort.h"

namespace {

void check_sorts(std::vector<uint64_t> keys) {
  std::vector<uint64_t> expected = keys, scratch;
  std::sort(expected.begin(), expected.end());
  kdt::builder::radix_sort(keys.data(), keys.size(), scratch);
  CHECK(keys == expected);
}

}  // namespace

TEST_CASE("radix_sort sorts as std::sort does", "[builder][sort]") {
  std::mt19937_64 rng(5);
  for (size_t n : {0, 1, 2, 3, 17, 256, 1000, 40000}) {
    INFO("n " << n);
    std::vector<uint64_t> keys(n);
    for (auto& k : keys) k = rng();
    check_sorts(keys);
    // Keys that agree on their upper and middle bytes, with small low parts (a node's events).
    for (auto& k : keys) k = 0x8123450000000000ull | (rng() & 0x00000fffc0003fffull);
    check_sorts(keys);
    for (auto& k : keys) k = 42;  // all equal: every pass skipped
    check_sorts(keys);
    for (size_t i = 0; i < n; ++i) keys[i] = n - i;  // descending
    check_sorts(keys);
  }
}
