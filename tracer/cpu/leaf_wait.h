// Whether a lane of a wide CPU kernel (avx512_tracer.h, avx2_tracer.h) at a non-empty leaf waits
// for the leaf's memory (prefetched) while the other lanes step on. It pays off only for trees far
// larger than the last-level cache, so by default each kernel chooses from the tree's leaf data
// size. The hits are the same either way.
#pragma once

namespace kdt::tracer {

enum class LeafWait { kBySize, kOff, kOn };

}  // namespace kdt::tracer
