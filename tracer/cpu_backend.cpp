#include "tracer/cpu_backend.h"

#include <fstream>
#include <utility>


namespace kdt::tracer {

CpuBackend::CpuBackend(const format::TreeView& tree, int threads, std::string label)
    : tree_(prepare_cpu_tree(ref_of(tree))), threads_(threads <= 0 ? hardware_threads() : threads), name_(std::move(label)) {
  if (name_.empty()) name_ = cpu_model_name() + " x" + std::to_string(threads_) + " threads";
}

std::string CpuBackend::name() const { return name_; }

void CpuBackend::trace(std::span<const Ray> rays, std::span<Hit> hits, Query query) {
  trace_cpu(tree_, rays, hits, query, threads_);
}

std::string cpu_model_name() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) {
        size_t start = line.find_first_not_of(" \t", colon + 1);
        if (start != std::string::npos) return line.substr(start);
      }
    }
  }
  return "cpu";
}

}  // namespace kdt::tracer
