// The build's large arrays (the binned levels' references and bounds, a node's events) in 2 MiB
// pages where the system offers them (Linux's transparent huge pages, "madvise" mode): the top
// levels write hundreds of MiB of fresh arrays, once each, and with 4 KiB pages their page faults
// and TLB misses were a sixth of the build (bench/LOG.md). Arrays below LargeArrays::kBytes, and
// every array on other systems, come from operator new as before.
#pragma once

#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace kdt::builder {

namespace large_arrays {
inline constexpr size_t kBytes = size_t(2) << 20;  // one huge page
// Memory for BYTES (at least kBytes), aligned to a huge page and advised to use them.
void* map(size_t bytes);
void unmap(void* data, size_t bytes) noexcept;
}  // namespace large_arrays

template <class T>
struct LargeArrayAllocator {
  using value_type = T;
  LargeArrayAllocator() = default;
  template <class U>
  LargeArrayAllocator(const LargeArrayAllocator<U>&) noexcept {}

  T* allocate(size_t n) {
    if (n > size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
    const size_t bytes = n * sizeof(T);
    if (bytes < large_arrays::kBytes) return static_cast<T*>(::operator new(bytes, std::align_val_t(alignof(T))));
    return static_cast<T*>(large_arrays::map(bytes));
  }
  void deallocate(T* p, size_t n) noexcept {
    const size_t bytes = n * sizeof(T);
    if (bytes < large_arrays::kBytes) ::operator delete(p, bytes, std::align_val_t(alignof(T)));
    else large_arrays::unmap(p, bytes);
  }
  template <class U>
  bool operator==(const LargeArrayAllocator<U>&) const noexcept { return true; }
};

template <class T>
using LargeVector = std::vector<T, LargeArrayAllocator<T>>;

// N uninitialised elements of a trivial type from LargeArrayAllocator: a page is resident only
// once written.
template <class T>
class LargeArray {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

 public:
  LargeArray() = default;
  explicit LargeArray(size_t n) : data_(n > 0 ? LargeArrayAllocator<T>().allocate(n) : nullptr), size_(n) {}
  LargeArray(const LargeArray&) = delete;
  LargeArray& operator=(const LargeArray&) = delete;
  LargeArray& operator=(LargeArray&& other) noexcept {
    std::swap(data_, other.data_), std::swap(size_, other.size_);
    return *this;
  }
  ~LargeArray() { reset(); }

  void reset() noexcept {
    if (data_) LargeArrayAllocator<T>().deallocate(data_, size_);
    data_ = nullptr, size_ = 0;
  }
  T* get() const { return data_; }
  T& operator[](size_t i) const { return data_[i]; }

 private:
  T* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace kdt::builder
