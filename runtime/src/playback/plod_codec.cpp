// SPDX-License-Identifier: MIT
// Compiled with -ffp-contract=off (runtime/CMakeLists.txt): decode() must round exactly as the
// JavaScript reader does.
#include "poselod/playback/impl/plod_codec.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace poselod {
namespace {

double sign_of(double x) { return x >= 0 ? 1.0 : -1.0; }

// The snorm range of an octahedral lane: values -m..m stored as 0..2m.
uint32_t oct_half(uint32_t bits) { return (1u << (bits - 1)) - 1; }

void decode_octahedral(const uint16_t* q, uint32_t bits, float* out) {
  const double m = double(oct_half(bits));
  double x = (double(q[0]) - m) / m, y = (double(q[1]) - m) / m;
  const double z = 1.0 - std::fabs(x) - std::fabs(y);
  if (z < 0) {
    const double t = x;
    x = (1.0 - std::fabs(y)) * sign_of(t);
    y = (1.0 - std::fabs(t)) * sign_of(y);
  }
  const double len = std::sqrt(x * x + y * y + z * z);
  out[0] = float(x / len);
  out[1] = float(y / len);
  out[2] = float(z / len);
}

void encode_octahedral(const float* n, uint32_t bits, uint16_t* q) {
  const double s = std::fabs(double(n[0])) + std::fabs(double(n[1])) + std::fabs(double(n[2]));
  double x = s > 0 && std::isfinite(s) ? double(n[0]) / s : 1.0, y = s > 0 && std::isfinite(s) ? double(n[1]) / s : 0.0;
  if (s > 0 && std::isfinite(s) && n[2] < 0) {
    const double t = x;
    x = (1.0 - std::fabs(y)) * sign_of(t);
    y = (1.0 - std::fabs(t)) * sign_of(y);
  }
  const double m = double(oct_half(bits));
  // The nearest of the four grid points around (x, y), by the decoded direction's angle.
  const double fx = std::floor(x * m), fy = std::floor(y * m);
  double best = -2;
  for (int dx = 0; dx < 2; ++dx)
    for (int dy = 0; dy < 2; ++dy) {
      const double cx = std::clamp(fx + dx, -m, m), cy = std::clamp(fy + dy, -m, m);
      const uint16_t c[2] = {uint16_t(cx + m), uint16_t(cy + m)};
      float d[3];
      decode_octahedral(c, bits, d);
      const double dot = s > 0 && std::isfinite(s) ? (d[0] * double(n[0]) + d[1] * double(n[1]) + d[2] * double(n[2])) / s
                                                   : double(d[0]);
      if (dot > best) best = dot, q[0] = c[0], q[1] = c[1];
    }
}

uint16_t grid_lane(float x, float lo, float step, uint32_t bits) {
  if (!(step > 0)) return 0;
  const double t = std::round((double(x) - double(lo)) / double(step));
  return uint16_t(std::clamp(t, 0.0, double((1u << bits) - 1)));
}

float grid_value(float lo, float step, uint16_t q) { return float(double(lo) + double(q) * double(step)); }

}  // namespace

bool PlodVertexCode::finish() {
  if (position_bits < 1 || position_bits > 16 || !(step >= 0) || !std::isfinite(step)) return false;
  if (weight_bits < 8 || weight_bits > 16) return false;
  const double top = double((1u << position_bits) - 1);
  for (float o : origin)
    if (!std::isfinite(o) || !std::isfinite(float(double(o) + top * double(step)))) return false;
  lanes = 3;
  float_stride = 3;
  lane_max.assign(3, uint16_t(top));
  for (const PlodAttributeCode& a : attributes) {
    switch (a.encoding) {
      case PlodEncoding::kGrid:
        if (a.bits < 1 || a.bits > 16 || a.components < 1 || a.components > 4) return false;
        for (uint32_t k = 0; k < a.components; ++k) {
          const double t = double((1u << a.bits) - 1);
          if (!std::isfinite(a.lo[k]) || !(a.step[k] >= 0) || !std::isfinite(a.step[k]) ||
              !std::isfinite(float(double(a.lo[k]) + t * double(a.step[k]))))
            return false;
          lane_max.push_back(uint16_t(t));
        }
        lanes += a.components;
        break;
      case PlodEncoding::kOctahedral:
      case PlodEncoding::kOctahedralSign: {
        const bool sign = a.encoding == PlodEncoding::kOctahedralSign;
        if (a.bits < 2 || a.bits > 16 || a.components != (sign ? 4 : 3)) return false;
        lane_max.push_back(uint16_t(2 * oct_half(a.bits)));
        lane_max.push_back(uint16_t(2 * oct_half(a.bits)));
        if (sign) lane_max.push_back(1);
        lanes += sign ? 3 : 2;
        break;
      }
      case PlodEncoding::kRaw:
        if (a.bits != 32 || a.components < 1 || a.components > 4) return false;
        lane_max.insert(lane_max.end(), size_t(a.components) * 2, uint16_t(0xFFFF));
        lanes += 2u * a.components;
        break;
      default: return false;
    }
    float_stride += a.components;
  }
  return true;
}

void PlodVertexCode::decode(const uint16_t* q, float* out) const {
  for (int k = 0; k < 3; ++k) out[k] = grid_value(origin[k], step, q[k]);
  q += 3;
  out += 3;
  for (const PlodAttributeCode& a : attributes) {
    switch (a.encoding) {
      case PlodEncoding::kGrid:
        for (uint32_t k = 0; k < a.components; ++k) out[k] = grid_value(a.lo[k], a.step[k], q[k]);
        q += a.components;
        break;
      case PlodEncoding::kOctahedral:
      case PlodEncoding::kOctahedralSign:
        decode_octahedral(q, a.bits, out);
        q += 2;
        if (a.encoding == PlodEncoding::kOctahedralSign) out[3] = *q++ ? 1.0f : -1.0f;
        break;
      case PlodEncoding::kRaw:
        for (uint32_t k = 0; k < a.components; ++k) {
          const uint32_t u = uint32_t(q[2 * k]) | uint32_t(q[2 * k + 1]) << 16;
          std::memcpy(&out[k], &u, 4);
        }
        q += 2 * a.components;
        break;
    }
    out += a.components;
  }
}

bool PlodVertexCode::valid(const uint16_t* q) const {
  for (uint32_t k = 0; k < lanes; ++k)
    if (q[k] > lane_max[k]) return false;
  q += 3;
  for (const PlodAttributeCode& a : attributes) {
    if (a.encoding == PlodEncoding::kRaw) {
      for (uint32_t k = 0; k < a.components; ++k) {
        const uint32_t u = uint32_t(q[2 * k]) | uint32_t(q[2 * k + 1]) << 16;
        float f;
        std::memcpy(&f, &u, 4);
        if (!std::isfinite(f)) return false;
      }
      q += 2 * a.components;
    } else {
      q += a.encoding == PlodEncoding::kGrid ? a.components : a.encoding == PlodEncoding::kOctahedral ? 2 : 3;
    }
  }
  return true;
}

void PlodVertexCode::encode(const float* in, uint16_t* q) const {
  for (int k = 0; k < 3; ++k) q[k] = grid_lane(in[k], origin[k], step, position_bits);
  q += 3;
  in += 3;
  for (const PlodAttributeCode& a : attributes) {
    switch (a.encoding) {
      case PlodEncoding::kGrid:
        for (uint32_t k = 0; k < a.components; ++k) q[k] = grid_lane(in[k], a.lo[k], a.step[k], a.bits);
        q += a.components;
        break;
      case PlodEncoding::kOctahedral:
      case PlodEncoding::kOctahedralSign:
        encode_octahedral(in, a.bits, q);
        q += 2;
        if (a.encoding == PlodEncoding::kOctahedralSign) *q++ = in[3] < 0 ? 0 : 1;
        break;
      case PlodEncoding::kRaw:
        for (uint32_t k = 0; k < a.components; ++k) {
          uint32_t u;
          std::memcpy(&u, &in[k], 4);
          q[2 * k] = uint16_t(u);
          q[2 * k + 1] = uint16_t(u >> 16);
        }
        q += 2 * a.components;
        break;
    }
    in += a.components;
  }
}

void plod_encode_weights(const float* w, uint32_t n, uint32_t total_q, uint16_t* out) {
  double sum = 0;
  for (uint32_t k = 0; k < n; ++k) sum += w[k] > 0 ? double(w[k]) : 0.0;
  uint32_t total = 0;
  double rest[8] = {};
  for (uint32_t k = 0; k < n && k < 8; ++k) {
    const double x = sum > 0 ? (w[k] > 0 ? double(w[k]) : 0.0) / sum * double(total_q) : (k == 0 ? double(total_q) : 0.0);
    out[k] = uint16_t(std::min(double(total_q), std::floor(x)));
    rest[k] = x - out[k];
    total += out[k];
  }
  while (total < total_q && n > 0) {
    uint32_t best = 0;
    for (uint32_t k = 1; k < n; ++k)
      if (rest[k] > rest[best]) best = k;
    ++out[best];
    rest[best] -= 1;
    ++total;
  }
}

void PlodCornerRings::reset(size_t vertex_count, size_t corner_count) {
  head_.assign(vertex_count, kNone);
  next_.assign(corner_count, kNone);
  prev_.assign(corner_count, kNone);
}

void PlodCornerRings::add(uint32_t vertex, uint32_t corner) {
  const uint32_t h = head_[vertex];
  next_[corner] = h;
  prev_[corner] = kNone;
  if (h != kNone) prev_[h] = corner;
  head_[vertex] = corner;
}

void PlodCornerRings::remove(uint32_t vertex, uint32_t corner) {
  const uint32_t p = prev_[corner], n = next_[corner];
  if (p != kNone) next_[p] = n;
  else head_[vertex] = n;
  if (n != kNone) prev_[n] = p;
  next_[corner] = prev_[corner] = kNone;
}

uint32_t PlodCornerRings::place(uint32_t vertex, uint32_t corner) const {
  uint32_t c = head_[vertex];
  for (uint32_t k = 0; k < kPlodRingPlaces && c != kNone; ++k, c = next_[c])
    if (c == corner) return k;
  return kNone;
}

uint32_t PlodCornerRings::at(uint32_t vertex, uint32_t place) const {
  if (place >= kPlodRingPlaces) return kNone;
  uint32_t c = head_[vertex];
  for (uint32_t k = 0; k < place && c != kNone; ++k) c = next_[c];
  return c;
}

}  // namespace poselod
