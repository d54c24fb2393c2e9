#include "tracer/camera.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace kdt::tracer {
namespace {

using V = std::array<double, 3>;
V sub(const V& a, const V& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V cross(const V& a, const V& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double length(const V& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
V normalized(const V& a, const char* what) {
  const double l = length(a);
  if (!(l > 0) || !std::isfinite(l)) throw std::invalid_argument(std::string("degenerate camera: ") + what);
  return {a[0] / l, a[1] / l, a[2] / l};
}

}  // namespace

std::array<double, 3> scene_centre(const format::SceneInfo& s) {
  return {0.5 * (double(s.bounds_min[0]) + s.bounds_max[0]), 0.5 * (double(s.bounds_min[1]) + s.bounds_max[1]),
          0.5 * (double(s.bounds_min[2]) + s.bounds_max[2])};
}

double scene_diagonal(const format::SceneInfo& s) {
  return length({double(s.bounds_max[0]) - s.bounds_min[0], double(s.bounds_max[1]) - s.bounds_min[1],
                 double(s.bounds_max[2]) - s.bounds_min[2]});
}

Camera default_camera(const format::SceneInfo& scene, uint32_t width, uint32_t height) {
  Camera cam;
  const V c = scene_centre(scene);
  const double d = scene_diagonal(scene);
  const V dir = normalized({0.3, 0.4, 1.0}, "");
  cam.eye = {c[0] + d * dir[0], c[1] + d * dir[1], c[2] + d * dir[2]};
  cam.target = c;
  cam.width = width;
  cam.height = height;
  return cam;
}

std::vector<Ray> camera_rays(const Camera& cam) {
  if (cam.width == 0 || cam.height == 0) throw std::invalid_argument("camera image size is zero");
  if (!(cam.vfov_degrees > 0 && cam.vfov_degrees < 180)) {
    throw std::invalid_argument("camera field of view must lie in (0, 180) degrees");
  }
  const V forward = normalized(sub(cam.target, cam.eye), "eye and target coincide");
  const V right = normalized(cross(forward, cam.up), "up vector along the view direction");
  const V up = cross(right, forward);
  const double h = std::tan(0.5 * cam.vfov_degrees * std::numbers::pi / 180.0);
  const double w = h * double(cam.width) / double(cam.height);
  std::vector<Ray> rays(size_t(cam.width) * cam.height);
  for (uint32_t y = 0; y < cam.height; ++y) {
    const double sy = h * (1.0 - 2.0 * (y + 0.5) / cam.height);
    for (uint32_t x = 0; x < cam.width; ++x) {
      const double sx = w * (2.0 * (x + 0.5) / cam.width - 1.0);
      V d;
      for (int k = 0; k < 3; ++k) d[k] = forward[k] + sx * right[k] + sy * up[k];
      const double l = length(d);
      Ray& r = rays[size_t(y) * cam.width + x];
      for (int k = 0; k < 3; ++k) {
        r.o[k] = float(cam.eye[k]);
        r.d[k] = float(d[k] / l);
      }
      r.tmin = 0;
      r.tmax = std::numeric_limits<float>::infinity();
    }
  }
  return rays;
}

}  // namespace kdt::tracer
