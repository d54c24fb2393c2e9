#include "reference.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace kdt::test {
using V = std::array<double, 3>;

namespace {

V vec(const builder::Vec3f& p) { return {p[0], p[1], p[2]}; }
V vec(const float* p) { return {p[0], p[1], p[2]}; }
V sub(const V& a, const V& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V cross(const V& a, const V& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

std::string describe(const tracer::Ray& r, const tracer::Hit& h, const std::vector<RefHit>& refs) {
  std::ostringstream s;
  s.precision(9);
  s << "ray o=(" << r.o[0] << "," << r.o[1] << "," << r.o[2] << ") d=(" << r.d[0] << "," << r.d[1]
    << "," << r.d[2] << ") [" << r.tmin << "," << r.tmax << "]: tracer prim=" << h.prim << " t=" << h.t
    << "; reference:";
  int shown = 0;
  for (size_t i = 0; i < refs.size() && shown < 5; ++i) {
    if (refs[i].t < r.tmin - 1e-3 * std::fabs(r.tmin)) continue;
    s << " (prim=" << refs[i].prim << " t=" << refs[i].t << " margin=" << refs[i].margin << ")";
    ++shown;
  }
  if (refs.empty()) s << " none";
  return s.str();
}

}  // namespace

ReferenceTracer::ReferenceTracer(const builder::TriangleSoup& soup) {
  tris_.reserve(soup.triangles.size());
  for (const auto& tri : soup.triangles) {
    const V v0 = vec(soup.vertices[tri[0]]), v1 = vec(soup.vertices[tri[1]]), v2 = vec(soup.vertices[tri[2]]);
    tris_.push_back({v0, sub(v1, v0), sub(v2, v0)});
  }
}

std::vector<RefHit> ReferenceTracer::hits(const tracer::Ray& ray) const {
  const V o = vec(ray.o), d = vec(ray.d);
  std::vector<RefHit> out;
  constexpr double kSlack = 1e-4;  // keep near misses, to see grazes
  for (uint32_t i = 0; i < tris_.size(); ++i) {
    const Tri& tri = tris_[i];
    const V p = cross(d, tri.e2);
    const double det = dot(tri.e1, p);
    if (det == 0.0) continue;
    const double inv = 1.0 / det;
    const V s = sub(o, tri.v0);
    const double u = dot(s, p) * inv;
    if (!(u >= -kSlack && u <= 1.0 + kSlack)) continue;
    const V q = cross(s, tri.e1);
    const double v = dot(d, q) * inv;
    const double margin = std::min({u, v, 1.0 - u - v});
    if (!(margin >= -kSlack)) continue;
    const V n = cross(tri.e1, tri.e2);
    const double cosine = std::fabs(det) / std::sqrt(dot(n, n) * dot(d, d));  // det = d . (e2 x e1)
    out.push_back(RefHit{dot(tri.e2, q) * inv, i, u, v, margin, cosine});
  }
  std::sort(out.begin(), out.end(), [](const RefHit& a, const RefHit& b) { return a.t < b.t; });
  return out;
}

std::string Agreement::summary() const {
  std::ostringstream s;
  s << rays << " rays, " << hits << " reference hits: " << same_answer << " same answer ("
    << 100.0 * same_fraction() << "%, " << ties << " exact ties), " << tolerated << " within tolerance, " << failures
    << " failures; " << clear << " clear rays (no graze), of those " << 100.0 * clear_same_fraction()
    << "% same; max distance error " << max_distance_error << " (x cos / (t + D/|d|)), max position error "
    << max_position_error << " (x cos / (t|d| + D))";
  return s.str();
}

double ReferenceTracer::barycentric_shift(uint32_t prim, double du, double dv) const {
  const Tri& tri = tris_[prim];
  const V shift = {du * tri.e1[0] + dv * tri.e2[0], du * tri.e1[1] + dv * tri.e2[1], du * tri.e1[2] + dv * tri.e2[2]};
  return std::sqrt(dot(shift, shift));
}

Agreement compare_to_reference(const builder::TriangleSoup& soup, double diagonal,
                               std::span<const tracer::Ray> rays, std::span<const tracer::Hit> hits,
                               bool occlusion) {
  Agreement a;
  const ReferenceTracer reference(soup);
  for (size_t i = 0; i < rays.size(); ++i) {
    const tracer::Ray& r = rays[i];
    const tracer::Hit& h = hits[i];
    const std::vector<RefHit> refs = reference.hits(r);
    const double scale = std::sqrt(dot(vec(r.d), vec(r.d)));
    auto tol = [&](const RefHit& x) {
      return kDistanceTol * (std::fabs(x.t) + diagonal / scale) / std::max(x.cosine, 1e-3);
    };
    const double tmin = r.tmin, tmax = r.tmax;
    // Reference hits in range and solidly inside their triangle.
    std::vector<const RefHit*> solid;
    for (const RefHit& x : refs) {
      if (x.t >= tmin && x.t <= tmax && x.margin > kGrazeMargin) solid.push_back(&x);
    }
    // Solid hits that no tolerance can excuse: in range by more than the distance tolerance.
    auto certain = [&](const RefHit* x) { return x->t >= tmin + tol(*x) && x->t <= tmax - tol(*x); };
    // Clear rays: no reference hit in range passes within kGrazeMargin of an edge.
    const bool clear = std::none_of(refs.begin(), refs.end(), [&](const RefHit& x) {
      return x.t >= tmin - tol(x) && x.t <= tmax + tol(x) && std::fabs(x.margin) <= kGrazeMargin;
    });
    ++a.rays;
    if (clear) ++a.clear;
    if (!solid.empty()) ++a.hits;
    bool ok = true, same = false;
    if (h.prim == tracer::kNoHit) {
      ok = std::none_of(solid.begin(), solid.end(), certain) && std::isinf(h.t) && h.t > 0;
      same = solid.empty();
    } else {
      const RefHit* mine = nullptr;
      for (const RefHit& x : refs) {
        if (x.prim == h.prim && x.margin >= -kGrazeMargin && (!mine || std::fabs(x.t - h.t) < std::fabs(mine->t - h.t))) mine = &x;
      }
      if (!mine || !(h.t >= r.tmin && h.t <= r.tmax)) {
        ok = false;
      } else {
        const double err = std::fabs(double(h.t) - mine->t);
        a.max_distance_error =
            std::max(a.max_distance_error, err * std::min(mine->cosine, 1.0) / (std::fabs(mine->t) + diagonal / scale));
        ok = err <= tol(*mine);
        const double reach = std::fabs(mine->t) * scale + diagonal;
        const double pos_err = reference.barycentric_shift(h.prim, double(h.u) - mine->u, double(h.v) - mine->v);
        a.max_position_error = std::max(a.max_position_error, pos_err * std::min(mine->cosine, 1.0) / reach);
        ok = ok && pos_err <= kPositionTol * reach / std::max(mine->cosine, 1e-3);
        if (!occlusion) {
          // No solid reference hit may lie nearer than the reported one by more than the tolerance.
          for (const RefHit* x : solid) {
            if (x->t < mine->t - tol(*mine) - tol(*x) && certain(x)) ok = false;
          }
          // Coincident triangles (duplicates in the mesh) tie exactly: either is the answer.
          const RefHit* nearest = solid.empty() ? nullptr : solid.front();
          same = nearest && (nearest->prim == h.prim ||
                             std::fabs(nearest->t - mine->t) <= 1e-12 * (std::fabs(mine->t) + diagonal / scale));
          if (same && nearest->prim != h.prim) ++a.ties;
        } else {
          same = !solid.empty();
        }
        // The tracer found a hit the reference calls a graze (or a tie): tolerated, not "same".
        if (solid.empty() && ok) same = false;
      }
    }
    if (!ok) {
      ++a.failures;
      if (a.examples.size() < 5) a.examples.push_back(describe(r, h, refs));
    } else if (same) {
      ++a.same_answer;
      if (clear) ++a.clear_same;
    } else {
      ++a.tolerated;
      if (a.tolerated_examples.size() < 3) a.tolerated_examples.push_back(describe(r, h, refs));
    }
  }
  return a;
}

}  // namespace kdt::test
