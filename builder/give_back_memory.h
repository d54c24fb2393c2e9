// Hands the allocator's free memory back to the system. A build frees millions of small blocks
// (its tree's nodes) that the allocator would keep resident for reuse, while the large arrays
// that follow are mapped afresh: without this, the peak is their sum.
#pragma once

#include <cstddef>

namespace kdt::builder {

void give_back_free_memory();

// Hands the whole pages inside [DATA, DATA + BYTES) back to the system (they read as zeros after;
// for memory that will not be read again, such as an array already copied).
void give_back_pages(const void* data, size_t bytes);

}  // namespace kdt::builder
