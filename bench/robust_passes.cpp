// robust_passes MESH...: how the GPU's two robust passes (tracer/cuda/trace_kernel.cu) split the
// work on the benchmark ray sets (spec/RAYS.md) of each mesh: the rays the first pass (float
// filter only, robust.h's FilterOnlyIntersector) gives up and the second traces again, and the
// time of each pass against the one-pass robust trace, on the scalar core, one thread (the
// fastest of three alternating rounds). Prints a
// table; no assertions (tests/tracer/test_filter_only_pass.cpp checks the hits).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/benchmark_sets.h"
#include "tracer/core/trace.h"

using namespace kdt;
using namespace kdt::tracer;

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

template <Query Q>
void row(const char* mesh, const char* set, const TreeRef& ref, const std::vector<Ray>& rays) {
  std::vector<Hit> hits(rays.size());
  std::vector<char> gave_up(rays.size());
  double one_pass_ms = 0, first_ms = 0, second_ms = 0;
  size_t retraced = 0;
  with_stack_size(ref.max_depth, [&](auto k) {
    constexpr int kStack = decltype(k)::value;
    one_pass_ms = first_ms = second_ms = 1e300;
    for (int round = 0; round < 3; ++round) {  // alternating, the fastest of each (a shared machine)
      auto t = std::chrono::steady_clock::now();
      for (size_t i = 0; i < rays.size(); ++i) hits[i] = trace_ray_robust<Q, kStack, false>(ref, rays[i]);
      one_pass_ms = std::min(one_pass_ms, ms_since(t));
      t = std::chrono::steady_clock::now();
      for (size_t i = 0; i < rays.size(); ++i) {
        bool g = false;
        hits[i] = trace_ray_robust<Q, kStack, false, FilterOnlyIntersector>(ref, rays[i], &g);
        gave_up[i] = g;
      }
      first_ms = std::min(first_ms, ms_since(t));
      t = std::chrono::steady_clock::now();
      retraced = 0;
      for (size_t i = 0; i < rays.size(); ++i)
        if (gave_up[i]) {
          hits[i] = trace_ray_robust<Q, kStack, false>(ref, rays[i]);
          ++retraced;
        }
      second_ms = std::min(second_ms, ms_since(t));
    }
  });
  std::printf("| %s | %s | %s | %zu | %.4f%% | %.1f | %.1f | %.1f | %.2f |\n", mesh, set,
              Q == Query::kClosest ? "closest" : "any", rays.size(), 100.0 * double(retraced) / double(rays.size()),
              one_pass_ms, first_ms, second_ms, one_pass_ms / (first_ms + second_ms));
}

}  // namespace

int main(int argc, char** argv) {
  builder::BuildOptions options;
  options.robust = true;
  return bench::for_each_benchmark_set(
      argc, argv, "robust_passes",
      "| mesh | set | query | rays | traced again | one pass ms | first pass ms | second pass ms | "
      "one pass / both |\n|---|---|---|---:|---:|---:|---:|---:|---:|\n",
      options, [](const char* mesh, const char* set, const TreeRef& ref, const std::vector<Ray>& rays) {
        row<Query::kClosest>(mesh, set, ref, rays);
        row<Query::kAny>(mesh, set, ref, rays);
      });
}
