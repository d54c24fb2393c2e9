// The CPU back end: the shared core on all cores, std::thread workers taking chunks of rays from
// an atomic counter (no TBB, so kdtrace runs on machines without our Debian packages); each
// worker traces its chunk one ray at a time or 48 at a time in AVX-512 lanes (3 groups of 16).
#pragma once

#include <span>

#include "format/kdt_file.h"
#include "tracer/core/ray.h"
#include "tracer/core/tree_ref.h"

namespace kdt::tracer {

// The core's view of a (host-resident) tree.
TreeRef ref_of(const format::TreeView& tree);

// Hardware threads, at least 1.
int hardware_threads();

// How each thread traces its rays: the core one ray at a time, or 48 rays per thread in AVX-512
// lanes (tracer/cpu/avx512_tracer.h; same hits, bit for bit). Adaptive: each thread starts with
// the wide kernel and every so often times a few rays on the other one, switching to whichever
// is faster on the rays at hand (the scalar kernel wins on coherent rays in small or indoor
// scenes, where its branches predict well; the wide one on incoherent rays and large trees).
// The hits do not depend on the choice. Auto: adaptive where the CPU has AVX-512, else scalar.
enum class CpuKernel { kAuto, kScalar, kAvx512, kAdaptive };

// The kernel AUTO resolves to on this CPU; throws std::runtime_error for kAvx512 without AVX-512.
CpuKernel resolve_cpu_kernel(CpuKernel kernel);
const char* cpu_kernel_name(CpuKernel kernel);  // "scalar", "avx512x16", "adaptive" (or "auto")

// Writes HITS[i] for RAYS[i] (HITS.size() == RAYS.size()). THREADS <= 0: all cores.
void trace_cpu(const TreeRef& tree, std::span<const Ray> rays, std::span<Hit> hits, Query query,
               int threads, CpuKernel kernel = CpuKernel::kAuto);

}  // namespace kdt::tracer
