// The CPU back end: the shared core on all cores, std::thread workers taking chunks of rays from
// an atomic counter (no TBB, so kdtrace runs on machines without our Debian packages).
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

// Writes HITS[i] for RAYS[i] (HITS.size() == RAYS.size()). THREADS <= 0: all cores.
void trace_cpu(const TreeRef& tree, std::span<const Ray> rays, std::span<Hit> hits, Query query,
               int threads);

}  // namespace kdt::tracer
