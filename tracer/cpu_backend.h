// The CPU tracer (tracer/cpu/) as a TraceBackend.
#pragma once

#include <string>

#include "format/kdt_file.h"
#include "tracer/backend.h"
#include "tracer/cpu/cpu_tracer.h"

namespace kdt::tracer {

class CpuBackend final : public TraceBackend {
 public:
  // THREADS = 0: all cores. The view (and the mapping behind it) must outlive the back end.
  CpuBackend(const format::TreeView& tree, int threads, std::string label = {});
  std::string name() const override;
  void trace(std::span<const Ray> rays, std::span<Hit> hits, Query query) override;

 private:
  CpuTree tree_;
  int threads_;
  std::string name_;
};

// The processor's model name (from /proc/cpuinfo), or "cpu" when it cannot be read.
std::string cpu_model_name();

}  // namespace kdt::tracer
