// Hands the allocator's free memory back to the system. A build frees millions of small blocks
// (its tree's nodes) that the allocator would keep resident for reuse, while the large arrays
// that follow are mapped afresh: without this, the peak is their sum.
#pragma once

namespace kdt::builder {

void give_back_free_memory();

}  // namespace kdt::builder
