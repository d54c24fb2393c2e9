// One GPU as a TraceBackend: a GpuTracer with the tree resident on its device.
#pragma once

#include <string>

#include "tracer/backend.h"
#include "tracer/cuda/gpu_tracer.h"

namespace kdt::tracer {

class GpuBackend final : public TraceBackend {
 public:
  GpuBackend(int device, const format::TreeView& tree, GpuTracerOptions options = {});
  std::string name() const override;  // "NVIDIA H100 80GB HBM3 #0"
  void trace(std::span<const Ray> rays, std::span<Hit> hits, Query query) override;

  GpuTracer& tracer() { return tracer_; }
  const GpuTiming& accumulated_timing() const { return timing_; }  // summed over trace() calls

 private:
  GpuTracer tracer_;
  GpuTiming timing_;
};

}  // namespace kdt::tracer
