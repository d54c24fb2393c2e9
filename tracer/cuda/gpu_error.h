// The error of the CUDA back end, on its own so that the CUDA-side helpers (cuda_check.h,
// device_buffer.h) need not include the tracer's API.
#pragma once

#include <stdexcept>

namespace kdt::tracer {

// Every CUDA failure: the message names the call, the device and the CUDA error; out-of-memory
// messages say how many bytes were needed and how many were free.
class GpuError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace kdt::tracer
