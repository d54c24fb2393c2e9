// Memory for the arrays of a depth-first recursion, taken and given back in stack order: a node
// of a sequential subtree takes its children's arrays and gives them back once both children are
// built (builder/sweep_build.cpp), so that no node allocates. Blocks are kept for the next use.
#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>
#include <type_traits>
#include <vector>

namespace kdt::builder {

class NodeArena {
 public:
  struct Mark {
    size_t block = 0, used = 0;
  };
  Mark mark() const { return {block_, used_}; }
  // Gives back everything taken since M.
  void release(Mark m) { block_ = m.block, used_ = m.used; }

  // N uninitialised elements.
  template <class T>
  T* take(size_t n) {
    static_assert(std::is_trivially_copyable_v<T> && alignof(T) <= kAlign);
    const size_t bytes = (n * sizeof(T) + kAlign - 1) / kAlign * kAlign;
    if (blocks_.empty() || used_ + bytes > blocks_[block_].size) next_block(bytes);
    std::byte* p = blocks_[block_].data.get() + used_;
    used_ += bytes;
    return reinterpret_cast<T*>(p);
  }

 private:
  static constexpr size_t kAlign = 16, kBlockBytes = size_t(1) << 20;
  struct Block {
    std::unique_ptr<std::byte[]> data;
    size_t size;
  };

  void next_block(size_t bytes) {
    const size_t next = blocks_.empty() ? 0 : block_ + 1;
    if (next >= blocks_.size() || blocks_[next].size < bytes) {
      blocks_.resize(next);  // the blocks past the current one are free: one large enough replaces them
      const size_t size = std::max(kBlockBytes, bytes);
      blocks_.push_back({std::make_unique_for_overwrite<std::byte[]>(size), size});
    }
    block_ = next, used_ = 0;
  }

  std::vector<Block> blocks_;
  size_t block_ = 0, used_ = 0;
};

}  // namespace kdt::builder
