// SPDX-License-Identifier: MIT
#pragma once

// Smaller glTF outputs: a written model's vertex data quantized with KHR_mesh_quantization, and
// its buffer views coded with meshoptimizer's codecs as EXT_meshopt_compression, the form
// three.js (MeshoptDecoder), Babylon.js and gltfpack read.
//
// Quantization, per mesh primitive attribute (float data only; integer data is kept):
//   POSITION of a skinned mesh: unsigned 16-bit integers on a grid of `position_bits` over the box
//     of every mesh bound to the same skin; the grid's offset and step go into that skin's inverse
//     bind matrices (so the skinned result is unchanged), morph position deltas are divided by the
//     step. A mesh that is also drawn without its skin, or with another, keeps float positions, as
//     static meshes do (their node transform may be animated or have children).
//   NORMAL, TANGENT: signed bytes, normalized; compressed, octahedral (meshopt's OCTAHEDRAL filter).
//   TEXCOORD_n, COLOR_n within [0, 1]: a 12-bit grid in unsigned 16-bit normalized values (error at
//     most 1.2e-4); outside [0, 1], floats.
//   Animation rotations (compressed only, not CUBICSPLINE): 12-bit quaternions (QUATERNION filter);
//     translations and scales: 15-bit mantissas, one exponent per vector (EXPONENTIAL filter).
// Accessors whose elements come out identical are written once (a repeated UV set, say).
//   WEIGHTS_n: unsigned 16-bit normalized, each vertex's weights summing exactly to 65535 (all but
//     the largest on a 12-bit grid); joints whose weight becomes 0 become joint 0.
// Compression: every buffer view of an accessor whose element stride is a multiple of 4 (vertex
// attributes padded to 4 bytes, animation data, inverse bind matrices) in ATTRIBUTES mode, and
// the indices of triangle lists in TRIANGLES mode; images and other views stay as they are. The
// views' uncompressed form lives in a fallback buffer without data, so both extensions become
// required.
//
// The model must be as the exporter writes it: one buffer, every buffer view used by an accessor
// or an image. Fails with a message naming the problem (a view nothing known uses, an accessor
// that cannot be read), leaving the model unusable.

#include <string>

#include <tiny_gltf.h>

namespace poselod {

struct GltfCompression {
  bool quantize = false;  // KHR_mesh_quantization
  bool compress = false;  // EXT_meshopt_compression (with quantization)
  int position_bits = 14;
};

bool compress_gltf(tinygltf::Model* model, const GltfCompression& options, std::string* error);

// The JSON of a model written by tinygltf, mended for what tinygltf cannot write: the extensions
// of buffers and buffer views (compress_gltf leaves them in their extras), and a fallback buffer
// that keeps no data, only its byteLength. Returns whether it changed the text.
bool mend_compressed_json(std::string* json_text, int indent);

}  // namespace poselod
