// The order of the triangle records in the file: the order in which a depth-first walk of the
// tree (below child first) first meets them. A leaf's triangles, and those of leaves close in
// space, then sit close in memory, so a ray's triangle tests touch fewer cache lines than with
// records in mesh order (871k-triangle dragon on 2 CPU cores: 4-8% faster; spec/BUILD.md).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "format/layout.h"

namespace kdt::builder {

// Renumbers LEAF_REFS (record indices below TRIANGLE_COUNT) into first-meeting order, each
// leaf's list kept ascending, and returns old_of_new: new record k is old record old_of_new[k].
// Records no leaf references (none in a built tree) go last, in their old order.
std::vector<uint32_t> depth_first_record_order(std::span<const format::Node> nodes,
                                               std::span<uint32_t> leaf_refs, size_t triangle_count);

}  // namespace kdt::builder
