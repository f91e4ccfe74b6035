// SPDX-License-Identifier: MIT
#include "gltf_quantize.h"

#include <meshoptimizer.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace poselod {
namespace {

void put(std::vector<unsigned char>* b, const void* p, size_t n) {
  const unsigned char* c = static_cast<const unsigned char*>(p);
  b->insert(b->end(), c, c + n);
}

}  // namespace

QuantizedElements grid_positions(const std::vector<float>& f, const PositionGrid& g) {
  QuantizedElements e;
  const size_t count = f.size() / 3;
  const double top = double((1 << g.bits) - 1);
  uint16_t lo[3] = {65535, 65535, 65535}, hi[3] = {0, 0, 0};
  e.stride = 8;
  for (size_t v = 0; v < count; ++v) {
    uint16_t q[4] = {0, 0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      const double t = g.step > 0 ? std::round((double(f[v * 3 + size_t(k)]) - g.origin[k]) / g.step) : 0.0;
      q[k] = uint16_t(std::clamp(t, 0.0, top));
      lo[k] = std::min(lo[k], q[k]);
      hi[k] = std::max(hi[k], q[k]);
    }
    put(&e.bytes, q, 8);
  }
  e.component_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  if (count > 0) e.min = {double(lo[0]), double(lo[1]), double(lo[2])}, e.max = {double(hi[0]), double(hi[1]), double(hi[2])};
  return e;
}

QuantizedElements grid_position_deltas(const std::vector<float>& f, double step) {
  QuantizedElements e;
  e.stride = 12;
  std::vector<double> lo(3, HUGE_VAL), hi(3, -HUGE_VAL);
  for (size_t i = 0; i < f.size(); ++i) {
    const float d = step > 0 ? float(double(f[i]) / step) : 0.0f;
    put(&e.bytes, &d, 4);
    lo[i % 3] = std::min(lo[i % 3], double(d));
    hi[i % 3] = std::max(hi[i % 3], double(d));
  }
  e.component_type = TINYGLTF_COMPONENT_TYPE_FLOAT;
  if (!f.empty()) e.min = lo, e.max = hi;
  return e;
}

QuantizedElements unit_vectors(const std::vector<float>& f, int nc, bool octahedral) {
  QuantizedElements e;
  const size_t count = f.size() / size_t(nc);
  // Normalized (a zero vector becomes +z), w its sign.
  std::vector<float> v4(count * 4, 0.0f);
  for (size_t v = 0; v < count; ++v) {
    const float* n = &f[v * size_t(nc)];
    const double len = std::sqrt(double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2]);
    for (int k = 0; k < 3; ++k) v4[v * 4 + size_t(k)] = len > 0 ? float(n[k] / len) : (k == 2 ? 1.0f : 0.0f);
    v4[v * 4 + 3] = nc == 4 ? (n[3] < 0 ? -1.0f : 1.0f) : 0.0f;
  }
  e.stride = 4;
  e.component_type = TINYGLTF_COMPONENT_TYPE_BYTE;
  e.normalized = true;
  if (octahedral) {
    e.bytes.resize(count * 4);
    if (count) meshopt_encodeFilterOct(e.bytes.data(), count, 4, 8, v4.data());
    e.filter = "OCTAHEDRAL";
    return e;
  }
  for (size_t v = 0; v < count; ++v) {
    int8_t q[4] = {0, 0, 0, 0};
    for (int k = 0; k < 3; ++k) q[k] = int8_t(std::lround(std::clamp(double(v4[v * 4 + size_t(k)]), -1.0, 1.0) * 127.0));
    if (nc == 4) q[3] = v4[v * 4 + 3] < 0 ? -127 : 127;
    put(&e.bytes, q, 4);
  }
  return e;
}

QuantizedElements quaternions(const std::vector<float>& f) {
  QuantizedElements e;
  const size_t count = f.size() / 4;
  e.stride = 8;
  e.bytes.resize(count * 8);
  if (count) meshopt_encodeFilterQuat(e.bytes.data(), count, 8, 12, f.data());
  e.filter = "QUATERNION";
  e.component_type = TINYGLTF_COMPONENT_TYPE_SHORT;
  e.normalized = true;
  return e;
}

QuantizedElements exponent_vectors(const std::vector<float>& f, int nc) {
  QuantizedElements e;
  const size_t count = f.size() / size_t(nc);
  e.stride = size_t(nc) * 4;
  e.bytes.resize(count * e.stride);
  if (count) meshopt_encodeFilterExp(e.bytes.data(), count, e.stride, 15, f.data());
  e.filter = "EXPONENTIAL";
  e.component_type = TINYGLTF_COMPONENT_TYPE_FLOAT;
  return e;
}

bool unit_range_values(const std::vector<float>& f, int nc, QuantizedElements* out) {
  for (float x : f)
    if (!(x >= 0.0f && x <= 1.0f)) return false;
  QuantizedElements e;
  const size_t count = f.size() / size_t(nc);
  e.stride = size_t(nc) * 2 % 4 == 0 ? size_t(nc) * 2 : size_t(nc) * 2 + 2;
  for (size_t v = 0; v < count; ++v) {
    uint16_t q[4] = {0, 0, 0, 0};
    for (int k = 0; k < nc; ++k)
      q[k] = uint16_t(std::min(65535L, std::lround(double(f[v * size_t(nc) + size_t(k)]) * 65535.0 / 16.0) * 16));
    put(&e.bytes, q, e.stride);
  }
  e.component_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  e.normalized = true;
  *out = std::move(e);
  return true;
}

void quantize_weights(const float* w, uint16_t q[4]) {
  double sum = 0;
  int largest = 0;
  for (int k = 0; k < 4; ++k) {
    sum += std::max(0.0f, w[k]);
    if (w[k] > w[largest]) largest = k;
  }
  uint32_t others = 0;
  for (int k = 0; k < 4; ++k) {
    if (k == largest) continue;
    const double x = sum > 0 ? std::max(0.0f, w[k]) / sum * 65535.0 : 0.0;
    q[k] = uint16_t(std::min(65520L, std::lround(x / 16.0) * 16));
    others += q[k];
  }
  if (others > 65535) {  // cannot happen with the largest weight left out, but stay exact
    for (int k = 0; k < 4; ++k) q[k] = k == largest ? 65535 : 0;
    return;
  }
  q[largest] = uint16_t(65535 - others);
}

QuantizedElements skin_weights(const std::vector<float>& f) {
  QuantizedElements e;
  e.stride = 8;
  for (size_t v = 0; v + 4 <= f.size(); v += 4) {
    uint16_t q[4];
    quantize_weights(&f[v], q);
    put(&e.bytes, q, 8);
  }
  e.component_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  e.normalized = true;
  return e;
}

QuantizedElements grid_inverse_binds(const std::vector<float>& f, const PositionGrid& g) {
  QuantizedElements e;
  e.stride = 64;
  for (size_t j = 0; j + 16 <= f.size(); j += 16) {
    const float* m = &f[j];  // column-major
    float r[16];
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 4; ++k) r[c * 4 + k] = float(double(m[c * 4 + k]) * g.step);
    for (int k = 0; k < 4; ++k)
      r[12 + k] = float(double(m[k]) * g.origin[0] + double(m[4 + k]) * g.origin[1] + double(m[8 + k]) * g.origin[2] + double(m[12 + k]));
    put(&e.bytes, r, 64);
  }
  e.component_type = TINYGLTF_COMPONENT_TYPE_FLOAT;
  return e;
}

}  // namespace poselod
