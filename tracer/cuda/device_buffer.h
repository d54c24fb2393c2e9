// Owning handles for device and pinned host memory; allocation failures name what was being
// allocated, the bytes needed and the bytes free on the device.
#pragma once

#include <cuda_runtime.h>

#include <cstddef>
#include <string>
#include <utility>

#include "tracer/cuda/cuda_check.h"

namespace kdt::tracer::cuda {

[[noreturn]] inline void throw_out_of_memory(const char* what, size_t bytes, int device,
                                             const char* kind) {
  (void)cudaGetLastError();  // allocation errors are not sticky: clear it
  size_t free_bytes = 0, total_bytes = 0;
  const bool known = cudaMemGetInfo(&free_bytes, &total_bytes) == cudaSuccess;
  std::string msg = std::string("GPU ") + std::to_string(device) + ": out of " + kind +
                    " memory for " + what + ": needed " + std::to_string(bytes) + " bytes";
  if (known)
    msg += " (device memory: " + std::to_string(free_bytes) + " of " + std::to_string(total_bytes) +
           " bytes free)";
  throw GpuError(msg);
}

// Device memory (cudaMalloc: 256-byte aligned, enough for the float4 and uint2 loads) and
// page-locked host memory (cudaHostAlloc: for asynchronous copies that overlap kernels).
struct DeviceMemory {
  static constexpr const char* kKind = "device";
  static cudaError_t allocate(void** p, size_t bytes) { return cudaMalloc(p, bytes); }
  static void release(void* p) { (void)cudaFree(p); }
};
struct PinnedMemory {
  static constexpr const char* kKind = "pinned host";
  // Portable: pinned for every device, whichever thread or device a back end traces from.
  static cudaError_t allocate(void** p, size_t bytes) {
    return cudaHostAlloc(p, bytes, cudaHostAllocPortable);
  }
  static void release(void* p) { (void)cudaFreeHost(p); }
};

template <class Memory>
class Buffer {
 public:
  Buffer() = default;
  Buffer(size_t bytes, const char* what, int device) : bytes_(bytes) {
    if (bytes == 0) return;
    const cudaError_t e = Memory::allocate(&ptr_, bytes);
    if (e == cudaErrorMemoryAllocation) throw_out_of_memory(what, bytes, device, Memory::kKind);
    if (e != cudaSuccess) throw_cuda_error(e, "allocation", __FILE__, __LINE__);
  }
  ~Buffer() {
    if (ptr_) Memory::release(ptr_);  // no throw from a destructor; errors surface elsewhere
  }
  Buffer(Buffer&& o) noexcept : ptr_(std::exchange(o.ptr_, nullptr)), bytes_(o.bytes_) {}
  Buffer& operator=(Buffer&& o) noexcept {
    std::swap(ptr_, o.ptr_);
    std::swap(bytes_, o.bytes_);
    return *this;
  }
  template <class T>
  T* as() const { return static_cast<T*>(ptr_); }
  size_t bytes() const { return bytes_; }

 private:
  void* ptr_ = nullptr;
  size_t bytes_ = 0;
};

using DeviceBuffer = Buffer<DeviceMemory>;
using PinnedBuffer = Buffer<PinnedMemory>;

// A CUDA event with timing, or a stream; destroyed with their owner.
class Event {
 public:
  Event() { KDT_CUDA_CHECK(cudaEventCreate(&e_)); }
  ~Event() { (void)cudaEventDestroy(e_); }
  Event(const Event&) = delete;
  Event& operator=(const Event&) = delete;
  cudaEvent_t get() const { return e_; }

 private:
  cudaEvent_t e_ = nullptr;
};

class Stream {
 public:
  Stream() { KDT_CUDA_CHECK(cudaStreamCreateWithFlags(&s_, cudaStreamNonBlocking)); }
  ~Stream() { (void)cudaStreamDestroy(s_); }
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;
  cudaStream_t get() const { return s_; }

 private:
  cudaStream_t s_ = nullptr;
};

// Milliseconds between two recorded, completed events.
inline double elapsed_ms(const Event& from, const Event& to) {
  float ms = 0;
  KDT_CUDA_CHECK(cudaEventElapsedTime(&ms, from.get(), to.get()));
  return double(ms);
}

}  // namespace kdt::tracer::cuda
