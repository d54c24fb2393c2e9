// From triangles to a tree ready to write: the builder's public entry point.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

#include "builder/phase_use.h"
#include "builder/triangle_soup.h"
#include "format/kdt_file.h"
#include "format/tree_stats.h"

namespace kdt::builder {

// Meshes up to this size are built by the exact sweep alone (the top levels of larger ones are
// binned: spec/BUILD.md).
inline constexpr uint32_t kDefaultBinnedAbove = 16384;

// Defaults are documented in spec/BUILD.md and `kdbuild --help`.
struct BuildOptions {
  float traversal_cost = format::kDefaultTraversalCost;        // K_T of the SAH
  float intersection_cost = format::kDefaultIntersectionCost;  // K_I of the SAH, per triangle (spec/BUILD.md: why 0.5)
  float empty_bonus = 0.2f;        // cost factor (1 - bonus) when one child is empty (W&H: 0.8)
  uint32_t max_leaf_size = 1;      // nodes with at most this many triangles are not split
  int max_depth = -1;              // -1: 8 + 1.3 log2 N (rounded)
  // Nodes with more triangles choose their plane among the boundaries of 1024 bins per axis
  // instead of every candidate (spec/BUILD.md, "Binned top levels"); 0: the exact sweep everywhere.
  uint32_t binned_above = kDefaultBinnedAbove;
  int threads = 0;                 // 0: all cores; the tree never depends on it
  // Bytes the build should stay within (0: no limit): where building in one go would need more,
  // it builds in parts (spec/BUILD.md, "Builds in parts"); the tree is the same. Refused with
  // InputError when even the mesh, the tree and the smallest parts would not fit.
  uint64_t memory_limit = 0;
  // The most references a part holds, set directly (tests and experiments; memory_limit derives it
  // from the memory otherwise); 0: from memory_limit.
  uint64_t part_refs = 0;
  // Store 0 for BuildInfo::build_seconds and ::threads, the only bytes of the file that depend
  // on the run rather than on the input: the file is then byte-identical across runs.
  bool reproducible = false;
  // Also write what the robust mode needs (spec/ROBUST.md; FORMAT.md's ROBUST_RECORDS, VERTICES).
  bool robust = false;
  // Also write the ROPES section (spec/FORMAT.md): per leaf its box and its six ropes.
  bool ropes = false;
  // Leave the triangle records out of the result (TreeData::triangles empty, 96 bytes a triangle
  // not held): write it with format::write_tree(path, data, record_source(soup, data))
  // (builder/record_source.h), which makes them as it writes them.
  bool defer_records = false;
  // Called from time to time with the fraction of work done (0..1); may be empty.
  std::function<void(double)> progress;
};

inline constexpr double kTinyEdgeUlps = 16;

inline int default_max_depth(size_t triangle_count) {
  return int(std::lround(8.0 + 1.3 * std::log2(double(triangle_count > 1 ? triangle_count : 1))));
}

struct BuildReport {
  uint32_t input_triangles = 0;
  uint32_t dropped_degenerate = 0;
  // Triangles with an edge shorter than kTinyEdgeUlps ulps of their largest coordinate: features
  // that float barely resolves where they are (the fast mode may misjudge rays near them).
  uint32_t tiny_features = 0;
  double seconds = 0;
  // Where the time and memory went: prepare (degenerate triangles, bounds), sweep (the tree),
  // layout (nodes, records, optional sections), statistics (the SAH cost).
  std::vector<PhaseUse> phases;
  // A build in parts: the most references a part could hold (0: built in one go), the parts, the
  // passes over the mesh, and the largest part.
  uint64_t part_refs = 0, largest_part = 0;
  uint32_t parts = 0, mesh_passes = 0;
};

// How a build within BuildOptions::memory_limit goes: the memory it counts on (bytes) and the
// parts' size (0: in one go).
struct MemoryPlan {
  uint64_t held = 0;           // already held: the mesh and the triangles kept
  uint64_t tree = 0;           // the tree to come (nodes, references, optional sections)
  uint64_t one_go = 0;         // the working set of a build in one go
  uint64_t part_refs = 0;      // 0: in one go
};

// The plan for TRIANGLES triangles (VERTICES vertices) while HELD bytes are resident; throws
// InputError naming NAME when LIMIT cannot hold the mesh, the tree and parts of a useful size.
MemoryPlan plan_memory(uint64_t limit, uint64_t held, size_t triangles, size_t vertices, const BuildOptions& options,
                       const std::string& name);

// Throws std::invalid_argument naming the field and the value when OPTIONS' costs cannot give a
// tree: traversal and intersection costs must be finite and positive, the empty bonus in [0, 1]
// (a NaN would only surface as a NaN SAH cost after the whole build); and when a memory limit or
// a part size comes without the binned top levels.
void check_build_options(const BuildOptions& options);

// Builds the SAH kd-tree with perfect splits and returns it in file layout (breadth-first nodes,
// leaf references, Plücker records, face ids, scene and build info). Checks OPTIONS first
// (check_build_options). Throws InputError if no triangle is left after dropping degenerate ones.
format::TreeData build_tree(const TriangleSoup& soup, const BuildOptions& options,
                            BuildReport* report = nullptr);

}  // namespace kdt::builder
