// The lane kernels' copy of a tree's leaves: each leaf's triangle records transposed into one
// field-major block (structure of arrays), so that one lane's ray takes the Plücker test against
// up to 8 of the leaf's triangles in one 8-wide step, instead of one scalar test per triangle with
// a mispredicted branch each, and reads them without going through the reference list. Built in
// memory from the mapped sections; the file does not change.
//
// Why: the non-empty leaves that rays reach hold a few references each, and the scalar leaf code
// (a mispredicted branch per test) was the largest cost there (bench/LOG.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "tracer/core/tree_ref.h"
#include "tracer/huge_pages.h"

namespace kdt::tracer {

inline constexpr int kRecordFloats = 24;  // format::TriangleRecord: three edge lines of 6, v0, normal

// The leaf with references [first, first + n) has its block at fields[24 * first]: float j of its
// i-th record at fields[24 * first + j * n + i]. As many floats as the tree has references (96
// bytes per reference), laid out by reference position; hence leaves must not share references.
struct LeafBlocks {
  std::unique_ptr<float[], FreeHugePages> fields;  // FLOATS entries, plus 8 of slack for the last 8-wide loads
  size_t floats = 0;
  // Robust trees: the robust filter's two bounds per reference (format::RobustRecord), laid out
  // the same way (bound j of the leaf's i-th record at bounds[2 * first + j * n + i]); else empty.
  std::unique_ptr<float[], FreeHugePages> bounds;
};

// Bytes the blocks of TREE take.
size_t leaf_block_bytes(const TreeRef& tree);

// True when no two leaves of TREE share a reference position (kdbuild's trees never do); only
// then can it have blocks.
bool leaves_disjoint(const TreeRef& tree);

// The blocks of TREE, whose sections must have been validated (format reader) and whose leaves
// must be disjoint.
LeafBlocks make_leaf_blocks(const TreeRef& tree);

}  // namespace kdt::tracer
