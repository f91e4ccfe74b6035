// SPDX-License-Identifier: MIT
#pragma once

// How a `.plod` stream (version 3, runtime/docs/plod_format.md) stores a mesh's vertex data and
// its small integers, shared by the writer (offline) and PlodDecoder so that both sides agree
// bit for bit. Not for engine code: the decoder's API is all an engine needs.
//
// - PlodVertexCode: a vertex's floats as 16-bit lanes (positions on one grid for the three axes,
//   normals and tangents octahedral, other attributes on a grid per component, integer
//   attributes as their float bits) and back. Decoding computes every value in double and rounds
//   it once to float, in a fixed order, so that the JavaScript reader (which computes in double)
//   gets the same floats; its source file is compiled without floating-point contraction.
// - zigzag and LEB128 varints for counts and relative indices.
// - PlodCornerRings: per vertex, the corners of the live triangles that use it, in the order
//   the edits made them, so that a moved corner is named by its place among its coarse vertex's
//   corners (a few bits) instead of by its index.
//
// Thread-safety: const members may be called concurrently; the rings are one reader's state.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace poselod {

constexpr uint32_t kPlodRingPlaces = 256;  // a ring place is named only below this (else the corner is given whole)
constexpr size_t kPlodSplitSections = 14;  // sections of a SPLITS payload, the split errors last

enum class PlodEncoding : uint8_t {
  kGrid = 0,            // per component: lo + q * step, q < 2^bits (bits 1..16)
  kOctahedral = 1,      // a unit 3-vector as two snorm lanes of `bits` (2..16) bits
  kOctahedralSign = 2,  // a tangent: octahedral xyz and a lane 0/1 for w = -1/+1
  kRaw = 3,             // each float's bits as two lanes (low, high): exact
};

struct PlodAttributeCode {
  PlodEncoding encoding = PlodEncoding::kGrid;
  uint8_t bits = 16;                // lane bits (grid, octahedral); 32 for raw
  uint8_t components = 1;           // floats it decodes to: 1..4 (octahedral 3, with sign 4)
  float lo[4] = {0, 0, 0, 0};       // grid only
  float step[4] = {0, 0, 0, 0};     // grid only, >= 0
};

struct PlodVertexCode {
  uint32_t position_bits = 14;      // 1..16
  uint32_t weight_bits = 12;        // 8..16: influence weights as integers summing to 2^bits - 1 (stored in 8 bits at 8, else 16)
  float origin[3] = {0, 0, 0};      // position k = origin[k] + q * step
  float step = 0;                   // >= 0
  std::vector<PlodAttributeCode> attributes;

  uint32_t weight_total() const { return (1u << weight_bits) - 1; }

  // Derived by finish(): lanes per vertex, floats per vertex, and each lane's largest value.
  uint32_t lanes = 3, float_stride = 3;
  std::vector<uint16_t> lane_max;

  // Computes the derived members; false if a field is out of range (bits, components, encodings
  // against component counts, a step that is negative or not finite, a grid whose largest value
  // is not finite).
  bool finish();
  // One vertex: lanes[lanes] -> out[float_stride]. The lanes must be valid().
  void decode(const uint16_t* lanes, float* out) const;
  // True if every lane is at most its lane_max and every raw float decodes finite.
  bool valid(const uint16_t* lanes) const;
  // One vertex: in[float_stride] -> lanes[lanes], the nearest code (values clamped to the grid).
  void encode(const float* in, uint16_t* lanes) const;
};

// Weights (at most 8) as integers that sum to exactly `total` (255 or 65535; the largest
// remainders take the rounding); they decode as q / total.
void plod_encode_weights(const float* weights, uint32_t count, uint32_t total, uint16_t* out);
inline float plod_decode_weight(uint32_t q, uint32_t total) { return float(double(q) / double(total)); }

// Split errors as the upper 16 bits of the float, rounded up (non-negative floats keep their order,
// so a non-increasing sequence stays one); about 0.4% relative precision.
inline uint16_t plod_encode_error(float e) {
  uint32_t u;
  std::memcpy(&u, &e, 4);
  const uint32_t q = (u >> 16) + ((u & 0xFFFF) != 0 ? 1 : 0);
  return uint16_t(q < 0x7F80 ? q : 0x7F7F);  // finite
}
inline float plod_decode_error(uint16_t q) {
  const uint32_t u = uint32_t(q) << 16;
  float e;
  std::memcpy(&e, &u, 4);
  return e;
}
constexpr uint16_t kPlodErrorStart = 0x7F80;  // a chunk's first error is coded against this (infinity's upper bits)

// An added triangle named from its split (PlodTriangleForm): which corner holds the new vertex and
// which its parent, the third vertex then named in the parent's ring. Forms 0..5; kPlodTriangleExplicit
// gives the three indices instead.
constexpr uint8_t kPlodTriangleExplicit = 6;
inline void plod_triangle_form(uint8_t form, uint32_t* new_corner, uint32_t* parent_corner, uint32_t* other_corner) {
  *new_corner = form / 2u;
  *parent_corner = (*new_corner + 1 + form % 2u) % 3u;
  *other_corner = 3u - *new_corner - *parent_corner;
}

inline uint16_t plod_zigzag16(uint16_t value, uint16_t predicted) {
  const int16_t d = int16_t(uint16_t(value - predicted));
  return uint16_t(uint16_t(d) << 1) ^ uint16_t(d >> 15);
}
inline uint16_t plod_unzigzag16(uint16_t code, uint16_t predicted) {
  const uint16_t d = uint16_t(code >> 1) ^ uint16_t(-(code & 1));
  return uint16_t(predicted + d);
}
inline uint32_t plod_zigzag32(int32_t v) { return (uint32_t(v) << 1) ^ uint32_t(v >> 31); }
inline int32_t plod_unzigzag32(uint32_t z) { return int32_t(z >> 1) ^ -int32_t(z & 1); }

inline void plod_put_varint(std::vector<uint8_t>* out, uint32_t v) {
  while (v >= 0x80) {
    out->push_back(uint8_t(v | 0x80));
    v >>= 7;
  }
  out->push_back(uint8_t(v));
}

// The rings of every vertex over a fixed set of corner slots (slot * 3 + k). add() puts a corner
// at the front of its vertex's ring, remove() takes it out (constant time); place() and at() walk
// a ring (at most kPlodRingPlaces steps). A corner is in at most one ring.
class PlodCornerRings {
 public:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;

  void reset(size_t vertex_count, size_t corner_count);
  void add(uint32_t vertex, uint32_t corner);
  void remove(uint32_t vertex, uint32_t corner);  // the corner must be in the vertex's ring
  // The corner's place in the vertex's ring, or kNone (not there, or not below kPlodRingPlaces).
  uint32_t place(uint32_t vertex, uint32_t corner) const;
  // The corner at `place` in the vertex's ring, or kNone if the ring is shorter.
  uint32_t at(uint32_t vertex, uint32_t place) const;

 private:
  std::vector<uint32_t> head_, next_, prev_;
};

}  // namespace poselod
