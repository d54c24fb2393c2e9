// Turning a built subtree of TmpNodes into a CompactSubtree (builder/tmp_tree.h).
#pragma once

#include "builder/tmp_tree.h"

namespace kdt::builder {

// Moves the tree rooted at SUBTREE into OUT as one compacted subtree (OUT.axis = 4), freeing
// SUBTREE's nodes as it goes. Throws std::length_error when a count exceeds the 30 bits it has.
void compact_subtree(TmpNode& subtree, TmpNode& out);

}  // namespace kdt::builder
