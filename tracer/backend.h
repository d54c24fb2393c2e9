// A tracer back end as the dispatcher sees it: something that turns a span of rays into the span
// of their hits. The CPU tracer (cpu_backend.h) and each GPU (cuda/gpu_backend.h) implement it.
#pragma once

#include <span>
#include <string>

#include "tracer/core/ray.h"

namespace kdt::tracer {

class TraceBackend {
 public:
  virtual ~TraceBackend() = default;

  // Human name for reports: the card's or the CPU's name, with its index where there are several.
  virtual std::string name() const = 0;

  // Writes hits[i] for rays[i]; HITS has the size of RAYS. May throw; the caller stops then.
  // Called from one host thread at a time, not necessarily the thread that built the back end.
  virtual void trace(std::span<const Ray> rays, std::span<Hit> hits, Query query) = 0;
};

}  // namespace kdt::tracer
