// SPDX-License-Identifier: MIT
#include "preview/face_colors.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace poselod {
namespace {

uint8_t to_byte(double v) {
  if (!(v > 0)) return 0;
  if (v >= 255) return 255;
  return uint8_t(std::lround(v));
}

glm::dvec3 vertex(const std::vector<float>& positions, uint32_t index) {
  const float* p = positions.data() + size_t(index) * 3;
  return {p[0], p[1], p[2]};
}

struct Stop {
  double t;
  double r, g, b;
};

template <size_t N>
Rgb ramp(const Stop (&stops)[N], double t) {
  if (!(t > 0)) t = 0;  // also NaN
  if (t > 1) t = 1;
  for (size_t i = 1; i < N; ++i) {
    if (t <= stops[i].t || i + 1 == N) {
      const Stop& a = stops[i - 1];
      const Stop& c = stops[i];
      const double f = c.t > a.t ? std::min(1.0, std::max(0.0, (t - a.t) / (c.t - a.t))) : 1.0;
      return {to_byte(a.r + (c.r - a.r) * f), to_byte(a.g + (c.g - a.g) * f), to_byte(a.b + (c.b - a.b) * f)};
    }
  }
  return {to_byte(stops[0].r), to_byte(stops[0].g), to_byte(stops[0].b)};
}

uint32_t hash32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

Rgb hsv(double h, double s, double v) {
  h = (h - std::floor(h)) * 6.0;
  const int sector = std::min(5, int(h));
  const double f = h - sector;
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (sector) {
    case 0: r = v, g = t, b = p; break;
    case 1: r = q, g = v, b = p; break;
    case 2: r = p, g = v, b = t; break;
    case 3: r = p, g = q, b = v; break;
    case 4: r = t, g = p, b = v; break;
    default: r = v, g = p, b = q; break;
  }
  return {to_byte(r * 255), to_byte(g * 255), to_byte(b * 255)};
}

}  // namespace

std::vector<Rgb> flat_colors(size_t triangle_count, Rgb color) { return std::vector<Rgb>(triangle_count, color); }

std::vector<Rgb> random_colors(size_t triangle_count, uint32_t seed) {
  std::vector<Rgb> colors(triangle_count);
  const uint32_t salt = hash32(seed * 0x9E3779B9u + 0x632BE5ABu);
  for (size_t i = 0; i < triangle_count; ++i) {
    const uint64_t index = i;
    const uint32_t h = hash32(uint32_t(index) ^ hash32(uint32_t(index >> 32) ^ salt));
    const double hue = double(h & 0xFFFFu) / 65536.0;
    const double sat = 0.40 + 0.35 * double((h >> 16) & 0xFFu) / 255.0;
    const double val = 0.80 + 0.20 * double(h >> 24) / 255.0;
    colors[i] = hsv(hue, sat, val);
  }
  return colors;
}

std::vector<Rgb> area_colors(const std::vector<float>& positions, const std::vector<uint32_t>& indices,
                             double reference_area, double decades) {
  static const Stop kStops[] = {{0.00, 40, 70, 230},  {0.25, 40, 200, 230}, {0.50, 60, 200, 70},
                                {0.75, 245, 225, 50}, {1.00, 225, 40, 35}};
  const size_t vertex_count = positions.size() / 3;
  std::vector<Rgb> colors(indices.size() / 3);
  for (size_t t = 0; t < colors.size(); ++t) {
    const uint32_t i0 = indices[t * 3], i1 = indices[t * 3 + 1], i2 = indices[t * 3 + 2];
    double area = 0;
    if (i0 < vertex_count && i1 < vertex_count && i2 < vertex_count) {
      const glm::dvec3 p0 = vertex(positions, i0);
      const glm::dvec3 n = glm::cross(vertex(positions, i1) - p0, vertex(positions, i2) - p0);
      area = 0.5 * std::sqrt(glm::dot(n, n));
    }
    double value;
    if (!(area > 0)) value = 0;
    else if (!(reference_area > 0)) value = 1;  // no meaningful reference: everything is "large"
    else if (!(decades > 0)) value = area > reference_area ? 1 : 0;
    else value = std::log10(area / reference_area) / decades;
    colors[t] = ramp(kStops, value);
  }
  return colors;
}

std::vector<Rgb> heat_colors(const std::vector<float>& values, double max_value) {
  static const Stop kStops[] = {{0.0, 235, 240, 255}, {0.5, 255, 225, 60}, {1.0, 220, 30, 25}};
  std::vector<Rgb> colors(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    double t;
    if (max_value > 0) t = v / max_value;
    else t = v > 0 ? 1 : 0;
    colors[i] = ramp(kStops, t);
  }
  return colors;
}

}  // namespace poselod
