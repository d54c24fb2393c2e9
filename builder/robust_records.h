// What a robust tree adds to the file (spec/FORMAT.md: ROBUST_RECORDS, VERTICES): each record's
// vertices, for the exact decisions of spec/ROBUST.md, and the bounds of its float filter.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "builder/triangle_soup.h"
#include "format/layout.h"

namespace kdt::builder {

// The bounds of RobustRecord for the triangle (a, b, c) relative to ORIGIN in units of
// 2^SCALE_LOG2, as make_record takes it (plucker_records.h).
void robust_bounds(const Vec3f& a, const Vec3f& b, const Vec3f& c, const std::array<float, 3>& origin,
                   int scale_log2, format::RobustRecord& out);

// The vertices the records name, compacted (first use first), and each record's indices into
// them: record k is mesh face FACE_OF_RECORD[k] of SOUP.
struct RobustSections {
  std::vector<format::RobustRecord> records;
  std::vector<float> vertices;
};
RobustSections robust_sections(const TriangleSoup& soup, std::span<const uint32_t> face_of_record,
                               const std::array<float, 3>& origin, int scale_log2);

}  // namespace kdt::builder
