// A build in parts, so that its memory is bounded by a limit rather than by the mesh (kdbuild
// --memory-limit, spec/BUILD.md "Builds in parts"). The binned top levels are chosen from passes
// over the mesh that keep only bin counts (every triangle walked down the levels chosen so far,
// clipped where it straddles a plane, as the binned levels clip it); each node of at most
// SweepParams::part_refs references becomes a part, collected by one more pass, alone or with
// neighbours up to that many references, and built as the binned levels build a node. The tree
// is the one the binned levels build with every reference held at once.
#pragma once

#include <cstdint>

#include "builder/binned_levels.h"

namespace kdt::builder {

struct PartsReport {
  uint32_t passes = 0;  // over the mesh: one per top level, two per group of parts
  uint32_t parts = 0, groups = 0;
  uint64_t largest_part = 0;  // references (above part_refs only where no plane paid)
};

// Builds the tree of TRIS (all inside ROOT_BOX; more than params.part_refs and
// params.binned_above) into OUT; EXACT as for build_binned.
PartsReport build_in_parts(const MeshTriangles& tris, const Box3f& root_box, const SweepParams& params,
                           TmpNode& out, const ExactSubtree& exact);

}  // namespace kdt::builder
