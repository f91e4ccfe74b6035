// SPDX-License-Identifier: MIT
#pragma once

// The quantized forms of glTF vertex and animation data that `bake --quantize` and `--compress`
// write (gltf_compress.h): each takes `count` elements of float components, in order, and gives
// the elements' bytes at their stride (a multiple of 4), the component type and whether it is
// normalized, and the EXT_meshopt_compression filter the bytes are in (compression only). Pure
// functions; deterministic.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace poselod {

struct QuantizedElements {
  std::vector<unsigned char> bytes;
  size_t stride = 0;
  int component_type = 0;   // TINYGLTF_COMPONENT_TYPE_*
  bool normalized = false;
  const char* filter = nullptr;          // "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL" or none
  std::vector<double> min, max;          // bounds of the stored values (positions, deltas), else empty
};

// A skin's position grid: p = origin + q * step, q < 2^bits.
struct PositionGrid {
  double origin[3] = {0, 0, 0}, step = 0;
  int bits = 14;
};

// Positions (3 floats each) as unsigned 16-bit integers on the grid (non-normalized, stride 8).
QuantizedElements grid_positions(const std::vector<float>& xyz, const PositionGrid& g);
// Morph position deltas in grid steps (floats, stride 12).
QuantizedElements grid_position_deltas(const std::vector<float>& xyz, double step);
// Unit vectors (3 components; 4 for tangents, w kept as its sign) as normalized bytes, stride 4;
// `octahedral`: through meshopt's OCTAHEDRAL filter (8 bits).
QuantizedElements unit_vectors(const std::vector<float>& v, int components, bool octahedral);
// Unit quaternions: 12 bits, QUATERNION filter, normalized shorts (stride 8).
QuantizedElements quaternions(const std::vector<float>& xyzw);
// 3- or 4-component vectors: 15-bit mantissas with one exponent per vector, EXPONENTIAL filter.
QuantizedElements exponent_vectors(const std::vector<float>& v, int components);
// Values in [0, 1] (2 to 4 components) on a 12-bit grid held in unsigned 16-bit normalized
// values (multiples of 16; error at most 1.2e-4). False, leaving `out` alone, if a value is
// outside [0, 1] or not finite.
bool unit_range_values(const std::vector<float>& v, int components, QuantizedElements* out);
// Skin weights (4 per vertex) as unsigned 16-bit normalized values summing to exactly 65535.
QuantizedElements skin_weights(const std::vector<float>& w);
// One vertex's 4 weights as skin_weights stores them: all but the largest on a 12-bit grid
// (multiples of 16), the largest taking the rest of 65535.
void quantize_weights(const float* w, uint16_t q[4]);
// Inverse bind matrices (16 floats each, column-major) that skin the grid's integers to where the
// floats went: IBM * T(origin) * S(step).
QuantizedElements grid_inverse_binds(const std::vector<float>& matrices, const PositionGrid& g);

}  // namespace poselod
