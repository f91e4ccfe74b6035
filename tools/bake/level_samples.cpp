// SPDX-License-Identifier: MIT
#include "level_samples.h"

#include <algorithm>
#include <cmath>

#include "measure/triangle_area.h"
#include "shared_borders.h"

namespace poselod {
namespace {

// The drawn surface area of mesh i (world units squared).
double drawn_area(const ImportedScene& scene, size_t i) {
  const std::vector<double> p = drawn_positions(scene, i);
  const std::vector<uint32_t>& idx = scene.meshes[i].geometry.indices;
  double area = 0;
  for (size_t t = 0; t + 2 < idx.size(); t += 3) {
    const double* a = &p[size_t(idx[t]) * 3];
    const double* b = &p[size_t(idx[t + 1]) * 3];
    const double* c = &p[size_t(idx[t + 2]) * 3];
    area += triangle_area(a, b, c);
  }
  return std::isfinite(area) ? area : 0.0;
}

}  // namespace

std::vector<size_t> level_sample_counts(const ImportedScene& scene, size_t samples) {
  const size_t n = scene.meshes.size();
  std::vector<size_t> out(n, samples);
  if (n < 2) return out;
  std::vector<double> area(n);
  double total = 0;
  for (size_t i = 0; i < n; ++i) total += area[i] = drawn_area(scene, i);
  if (!(total > 0)) return out;
  for (size_t i = 0; i < n; ++i)
    out[i] = std::min(samples, std::max(kMinLevelSamples, size_t(std::llround(double(samples) * area[i] / total))));
  return out;
}

}  // namespace poselod
