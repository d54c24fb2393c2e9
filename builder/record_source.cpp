#include "builder/record_source.h"

#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <memory>

#include "builder/plucker_records.h"

namespace kdt::builder {

format::TriangleSource record_source(const TriangleSoup& soup, const format::TreeData& data, int threads) {
  const std::array<float, 3> origin = {data.scene.frame_origin[0], data.scene.frame_origin[1],
                                       data.scene.frame_origin[2]};
  const int scale_log2 = data.record_scale.scale_log2;
  // As build_tree's limit: never more threads than the machine runs (an arena of 100,000 crashes).
  const int cores = tbb::info::default_concurrency();
  auto arena = std::make_shared<tbb::task_arena>(threads > 0 ? std::min(threads, cores) : cores);
  return [&soup, &data, origin, scale_log2, arena](uint64_t first, std::span<format::TriangleRecord> out) {
    arena->execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, out.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t k = r.begin(); k < r.end(); ++k) {
          const uint64_t record = first + k;
          const auto& f = soup.triangles[data.face_ids.empty() ? record : data.face_ids[record]];
          out[k] = make_record(soup.vertices[f[0]], soup.vertices[f[1]], soup.vertices[f[2]], origin, scale_log2);
        }
      });
    });
  };
}

}  // namespace kdt::builder
