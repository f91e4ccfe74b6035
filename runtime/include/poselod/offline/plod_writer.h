// SPDX-License-Identifier: MIT
#pragma once

// Writes progressive meshes and their skins as a `.plod` stream (runtime/docs/plod_format.md),
// the format PlodDecoder reads incrementally.
//
// Inputs are borrowed for the call. Each mesh's vertex data is quantized (options.quantization,
// plod_quantize.h; one position grid over the box of every mesh's positions, so that pieces that
// meet stay joined): a reader decodes exactly plod_quantized() of it, and the error that adds,
// measured over the mesh's poses, is added to every entry of its level table and stored with the
// mesh. The splits of each mesh are cut into SPLITS chunks of about `first_chunk_bytes`,
// doubling up to `chunk_bytes` payload bytes before compression (at least one split each); every
// payload is then one zstd frame (`compression_level`). The
// chunks of all meshes are interleaved largest error first, so that any prefix of the stream has
// refined where the error is largest: a chunk's key is the largest split error (world units: the
// mesh's split_error times its error_scale) from its first split to the mesh's end, which never
// increases along a mesh, and the meshes' chunks merge by key (equal keys: the lower mesh first).
// Output is deterministic: the same inputs give the same bytes. Fails with kInvalidArgument,
// naming the problem in `out_message`, if a mesh does not validate, refers to a skin that is not
// given, has a level table that is not ordered (splits increasing, error non-increasing, finite),
// an error_scale that is not positive and finite, a bounding sphere that is not finite, poses
// that do not cover its joints, or counts the format cannot hold, or if the options are out of
// range; `out` is then
// left empty. Thread-safe for distinct outputs.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "poselod/base/status.h"
#include "poselod/offline/plod_quantize.h"
#include "poselod/offline/progressive_mesh_data.h"
#include "poselod/offline/skinning_poses.h"
#include "poselod/playback/lod_select.h"

namespace poselod {

struct PlodSkinSource {
  std::vector<std::string> joints;  // node names
  std::vector<float> inverse_bind;  // 16 per joint, column-major
};

struct PlodMeshSource {
  std::string name, node;  // the mesh, and the node that instances it
  int32_t skin = -1;       // index into the skins, -1 for a static mesh
  const ProgressiveMeshData* data = nullptr;
  std::vector<LevelError> levels;  // measured error table (may be empty)
  double error_scale = 1.0;        // world units per model unit: orders the meshes' chunks; stored
  // Bounding sphere (centre xyz, radius; model units, in the space the mesh is drawn in: skinned
  // meshes after skinning) over the poses the mesh is expected in, which LOD selection measures
  // distances to (plod_bounds). A negative radius (the default): plod_bounds without poses.
  std::array<float, 4> bounds = {0, 0, 0, -1};
  // The poses the mesh is baked for (null: the bind pose), over which the quantization error is
  // measured; borrowed for the call.
  const SkinningPoses* poses = nullptr;
};

struct PlodWriteOptions {
  uint32_t chunk_bytes = 64 * 1024;       // target payload of a SPLITS chunk
  uint32_t first_chunk_bytes = 4 * 1024;  // a mesh's first SPLITS chunks double from this up to chunk_bytes,
                                          // so the first refinements arrive soon after the base
                                          // (both before compression)
  int compression_level = 9;              // zstd's level for every chunk (1..19; 9 measured: 0.1 s per 5 MB)
  PlodQuantization quantization;          // bits per position, normal, weight and other attribute
  bool ring_connectivity = true;          // false: every moved corner and added triangle given whole
                                          // (the escape forms; what naming them in rings saves)
};

// The sphere (centre xyz, radius; model units) around every position `d` holds (vertices as they
// enter and every update), skinned into each of `poses` with its influences (as stored when
// `poses` is null or the mesh has no influences): the centre of their box and the largest distance
// from it, rounded up so that the float sphere holds them all. What PlodMeshSource::bounds is for.
std::array<float, 4> plod_bounds(const ProgressiveMeshData& d, const SkinningPoses* poses);

Status write_plod(const std::vector<PlodSkinSource>& skins, const std::vector<PlodMeshSource>& meshes,
                  const PlodWriteOptions& options, std::vector<uint8_t>* out, std::string* out_message);

}  // namespace poselod
