#include "tracer/cuda/gpu_backend.h"

namespace kdt::tracer {

GpuBackend::GpuBackend(int device, const format::TreeView& tree, GpuTracerOptions options)
    : tracer_(device, tree, options) {}

std::string GpuBackend::name() const {
  return tracer_.info().name + " #" + std::to_string(tracer_.info().index);
}

void GpuBackend::trace(std::span<const Ray> rays, std::span<Hit> hits, Query query) {
  GpuTiming t;
  tracer_.trace(rays, hits, query, &t);
  timing_.upload_ms += t.upload_ms;
  timing_.kernel_ms += t.kernel_ms;
  timing_.download_ms += t.download_ms;
}

}  // namespace kdt::tracer
