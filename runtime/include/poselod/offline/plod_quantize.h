// SPDX-License-Identifier: MIT
#pragma once

// The quantization a `.plod` stream (version 3) applies to a progressive mesh's vertex data: the
// writer chooses a PlodVertexCode per mesh here, and what a reader decodes is exactly
// plod_quantized() of the data written, which tests compare against. The error it adds,
// measured over the poses the mesh is baked for, goes into the stream's level errors.
//
// Pure functions of their inputs (deterministic, thread-safe).

#include <array>
#include <cstdint>

#include "poselod/offline/progressive_mesh_data.h"
#include "poselod/offline/skinning_poses.h"
#include "poselod/playback/impl/plod_codec.h"

namespace poselod {

struct PlodQuantization {
  uint32_t position_bits = 14;  // one grid over the box of the mesh's positions, its longest side (1..16)
  uint32_t normal_bits = 10;    // normals and tangents, octahedral, bits per lane (2..16)
  uint32_t weight_bits = 12;    // influence weights as integers summing to 2^bits - 1 (8..16)
  uint32_t generic_bits = 12;   // other attributes, each component over its range (1..16); morph
                                // position deltas ("TARGETk/POSITION") use the position step
                                // when 16 bits cover their range with it
  bool valid() const {
    return position_bits >= 1 && position_bits <= 16 && weight_bits >= 8 && weight_bits <= 16 && normal_bits >= 2 && normal_bits <= 16 && generic_bits >= 1 &&
           generic_bits <= 16;
  }
};

// The box (lo xyz, hi xyz) of every position `d` holds, as vertices enter and in every update;
// empty (lo > hi) without vertices.
std::array<float, 6> plod_position_box(const ProgressiveMeshData& d);

// The code for `d`'s vertex data (every value it holds, as vertices enter and in every update):
// positions on a grid over `box` (plod_position_box of every mesh in the stream, so that pieces
// of a character that meet quantize to the same points), normals (3 components) octahedral,
// tangents (4 components) octahedral with w's sign, 3-component tangents octahedral, discrete
// attributes exact (raw), the others on a grid per component. finish() has been called.
PlodVertexCode plod_vertex_code(const ProgressiveMeshData& d, const PlodQuantization& q, const std::array<float, 6>& box);

// `d` with every vertex record (entering, updates' coarse and fine sides) as a reader decodes it:
// floats through `code`, weights to code.weight_bits (plod_encode_weights), split errors to
// 16 bits (plod_encode_error). Joints and connectivity unchanged.
ProgressiveMeshData plod_quantized(const ProgressiveMeshData& d, const PlodVertexCode& code);

// The largest distance between a position of `d` and the same position as plod_quantized(d, code)
// holds it, each skinned with its own influences into every pose of `poses` (unskinned when null
// or without influences), over every vertex record (entering and updated); no copy is made. The
// Hausdorff distance between the two meshes at any level is at most this, in every pose.
double plod_quantization_error(const ProgressiveMeshData& d, const PlodVertexCode& code, const SkinningPoses* poses);

}  // namespace poselod
