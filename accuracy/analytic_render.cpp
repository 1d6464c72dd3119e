#include "accuracy/analytic_render.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <variant>

#include "synth/vec3.h"

namespace svx::accuracy {

bool shape_interval(const synth::Shape& shape, synth::Vec3 o, synth::Vec3 d, double& t0,
                    double& t1) {
  if (const auto* s = std::get_if<synth::Sphere>(&shape)) {
    const synth::Vec3 oc = o - s->center;
    const double b = synth::dot(oc, d), c = synth::dot(oc, oc) - s->radius * s->radius;
    const double disc = b * b - c;
    if (disc < 0) return false;
    const double r = std::sqrt(disc);
    t0 = -b - r;
    t1 = -b + r;
    return true;
  }
  if (const auto* bx = std::get_if<synth::Box>(&shape)) {
    t0 = -1e300;
    t1 = 1e300;
    for (int a = 0; a < 3; ++a) {
      if (d[a] == 0.0) {
        if (o[a] < bx->min[a] || o[a] > bx->max[a]) return false;
        continue;
      }
      double ta = (bx->min[a] - o[a]) / d[a], tb = (bx->max[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    return t1 > t0;
  }
  if (const auto* sl = std::get_if<synth::Slab>(&shape)) {
    const double nd = synth::dot(sl->normal, d), no = synth::dot(sl->normal, o) - sl->offset;
    const double h = 0.5 * sl->thickness;
    if (nd == 0.0) {
      if (std::abs(no) > h) return false;
      t0 = -1e300;
      t1 = 1e300;
      return true;
    }
    t0 = (-h - no) / nd;
    t1 = (h - no) / nd;
    if (t0 > t1) std::swap(t0, t1);
    return true;
  }
  throw std::logic_error("analytic render: only spheres, boxes and slabs");
}

std::vector<ReferencePixel> analytic_render(const synth::Scene& scene,
                                            const render::CameraView& cam,
                                            const std::vector<render::Rgba>& table) {
  std::vector<ReferencePixel> img(std::size_t(cam.width) * std::size_t(cam.height));
  const synth::Box volume{
      {0, 0, 0},
      {double(scene.dims.x) * scene.spacing.x, double(scene.dims.y) * scene.spacing.y,
       double(scene.dims.z) * scene.spacing.z}};
  for (int py = 0; py < cam.height; ++py)
    for (int px = 0; px < cam.width; ++px) {
      const render::Ray ray = cam.ray(px, py);
      const synth::Vec3 o{ray.origin.x, ray.origin.y, ray.origin.z};
      const synth::Vec3 d = synth::normalized(synth::Vec3{ray.dir.x, ray.dir.y, ray.dir.z});
      double v0, v1;
      ReferencePixel p;
      if (shape_interval(volume, o, d, v0, v1)) {
        v0 = std::max(v0, 0.0);
        std::vector<double> ts{v0, v1};
        for (const auto& s : scene.shapes) {
          double a, b;
          if (!shape_interval(s.shape, o, d, a, b)) continue;
          if (a > v0 && a < v1) ts.push_back(a);
          if (b > v0 && b < v1) ts.push_back(b);
        }
        std::sort(ts.begin(), ts.end());
        for (std::size_t i = 0; i + 1 < ts.size() && v1 > v0; ++i) {
          const double l = ts[i + 1] - ts[i];
          if (l <= 0) continue;
          const synth::Vec3 m = o + d * (0.5 * (ts[i] + ts[i + 1]));
          const uint16_t value = synth::quantize(scene.value_at(m), scene.max_value());
          const render::Rgba e = table[value];
          const double alpha = 1.0 - std::exp(-double(e.a) * l);
          const double w = (1.0 - p.a) * alpha;
          p.r += w * e.r;
          p.g += w * e.g;
          p.b += w * e.b;
          p.a += w;
        }
      }
      img[std::size_t(py) * std::size_t(cam.width) + std::size_t(px)] = p;
    }
  return img;
}

std::vector<render::Rgba> to_rgba(const std::vector<ReferencePixel>& reference) {
  std::vector<render::Rgba> out(reference.size());
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const ReferencePixel& p = reference[i];
    out[i] = {float(p.r), float(p.g), float(p.b), float(p.a)};
  }
  return out;
}

}  // namespace svx::accuracy
