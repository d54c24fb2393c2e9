// plan_memory: whether a build fits BuildOptions::memory_limit in one go, and if not, the size of
// its parts. The estimates per triangle are the dragon family's (bench/RESULTS.md, "Builds in
// parts"), rounded up; the phase table says what a build really held.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "builder/build.h"

namespace kdt::builder {
namespace {

// The subtrees built so far, held until the layout (8 bytes a node, 4 a reference).
constexpr uint64_t kSubtreeBytes = 16;
// The layout's peak beyond the mesh: the subtrees becoming the file's arrays, the record order.
constexpr uint64_t kLayoutBytes = 32;
// A build in one go: every reference's index and clipped bounds, and its children's at the root.
constexpr uint64_t kOneGoBytes = 64;
// A part: its references collected (28 bytes each), then its children's at its first split.
constexpr uint64_t kPartBytes = 64;
// Parts below this share of the references would need too many passes over the mesh (two each).
constexpr uint64_t kMostParts = 16;

// Whole MiB, rounded up when UP (a limit named as enough must be enough), else to nearest.
std::string mib(uint64_t bytes, bool up = false) {
  const double m = double(bytes) / (1024.0 * 1024.0);
  char text[32];
  std::snprintf(text, sizeof text, "%.0f MiB", up ? std::ceil(m) : m);
  return text;
}

}  // namespace

MemoryPlan plan_memory(uint64_t limit, uint64_t held, size_t triangles, size_t vertices, const BuildOptions& options,
                       const std::string& name) {
  MemoryPlan plan;
  plan.held = held;
  const uint64_t n = triangles;
  plan.tree = n * kLayoutBytes + (options.robust ? n * 24 + uint64_t(vertices) * 12 : 0);
  plan.one_go = n * kOneGoBytes;
  if (options.part_refs > 0) {
    plan.part_refs = options.part_refs;
    return plan;
  }
  if (limit == 0) return plan;
  const uint64_t during_sweep = held + n * kSubtreeBytes;
  if (during_sweep + plan.one_go <= limit && held + plan.tree <= limit) return plan;  // fits in one go
  const uint64_t smallest_part = std::max<uint64_t>(uint64_t(options.binned_above) + 1, n / kMostParts);
  const uint64_t needed = std::max(held + plan.tree, during_sweep + smallest_part * kPartBytes);
  if (limit < needed)
    throw InputError(name + ": a memory limit of " + mib(limit) + " is too small for this mesh: the build holds " +
                     mib(held) + " already (the mesh of " + std::to_string(triangles) +
                     " triangles and the process), the tree needs about " + mib(plan.tree, true) +
                     " more, and a build in parts at least " + mib(needed, true) +
                     " in all; give a limit of at least " + mib(needed, true));
  plan.part_refs = std::max(smallest_part, (limit - during_sweep) / kPartBytes);
  return plan;
}

}  // namespace kdt::builder
