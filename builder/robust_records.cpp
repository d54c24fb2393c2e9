#include "builder/robust_records.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace kdt::builder {
namespace {

using Vec3d = std::array<double, 3>;

// The smallest float >= X (X finite, non-negative).
float round_up(double x) {
  const float f = float(x);
  return double(f) >= x ? f : std::nextafter(f, std::numeric_limits<float>::infinity());
}

}  // namespace

void robust_bounds(const Vec3f& a, const Vec3f& b, const Vec3f& c, const std::array<float, 3>& origin,
                   int scale_log2, format::RobustRecord& out) {
  Vec3d v[3];
  const Vec3f* in[3] = {&a, &b, &c};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) v[i][k] = std::ldexp(double((*in[i])[k]) - origin[k], -scale_log2);
  double moment = 0, edge = 0;
  for (int i = 0; i < 3; ++i) {
    const Vec3d& p = v[i];
    const Vec3d& q = v[(i + 1) % 3];
    double m = 0, e = 0;
    for (int k = 0; k < 3; ++k) {
      const int j = (k + 1) % 3, l = (k + 2) % 3;
      // |m_k| and, for the rounding of its double evaluation (p x q, as make_record computes
      // it), 2^-28 of the products' magnitudes: u * that bounds the 2^-52 error.
      m += std::fabs(p[j] * q[l] - p[l] * q[j]) + 0x1p-28 * (std::fabs(p[j] * q[l]) + std::fabs(p[l] * q[j]));
      e += std::fabs(q[k] - p[k]);
    }
    moment = std::max(moment, m);
    edge = std::max(edge, e);
  }
  out.moment_bound = round_up(moment * (1 + 0x1p-50));
  out.edge_bound = round_up(edge * (1 + 0x1p-50));
}

RobustSections robust_sections(const TriangleSoup& soup, std::span<const uint32_t> face_of_record,
                               const std::array<float, 3>& origin, int scale_log2) {
  RobustSections out;
  out.records.resize(face_of_record.size());
  std::vector<uint32_t> compact(soup.vertices.size(), UINT32_MAX);
  for (size_t r = 0; r < face_of_record.size(); ++r) {
    const auto& face = soup.triangles[face_of_record[r]];
    format::RobustRecord& rr = out.records[r];
    rr = {};
    for (int i = 0; i < 3; ++i) {
      uint32_t& index = compact[face[i]];
      if (index == UINT32_MAX) {
        index = uint32_t(out.vertices.size() / 3);
        for (const float c : soup.vertices[face[i]]) out.vertices.push_back(c);
      }
      rr.vertex[i] = index;
    }
    robust_bounds(soup.vertices[face[0]], soup.vertices[face[1]], soup.vertices[face[2]], origin, scale_log2, rr);
  }
  return out;
}

}  // namespace kdt::builder
