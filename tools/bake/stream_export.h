// SPDX-License-Identifier: MIT
#pragma once

// The `.plod` stream of a bake: the imported scene's skins (joint node names and inverse bind
// matrices) and each mesh's progressive mesh and measured level table, named after the glTF
// mesh and the node that instances it.

#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "gltf/gltf_import.h"
#include "poselod/offline/plod_quantize.h"
#include "poselod/offline/progressive_mesh_data.h"
#include "poselod/offline/skinning_poses.h"
#include "poselod/playback/lod_select.h"

namespace poselod {

// `progressive[i]` and `levels[i]` belong to scene.meshes[i], named `names[i]` (a mesh of
// pieces joined for the bake, join_pieces.h, is one stream mesh named after all of them), with
// `error_scales[i]` world units per model unit (the chunks go largest world error first) and
// `poses[i]` its sampled skinning poses (null for a static mesh), over which each mesh's bounding
// sphere and the quantization error are taken (plod_bounds, plod_writer.h), quantized with
// `quantization`. Fails (message in `error`) if the writer refuses the data.
bool encode_stream(const tinygltf::Model& model, const ImportedScene& scene, const std::vector<std::string>& names,
                   const std::vector<double>& error_scales, const std::vector<const SkinningPoses*>& poses,
                   const std::vector<ProgressiveMeshData>& progressive, const std::vector<std::vector<LevelError>>& levels,
                   uint32_t chunk_bytes, const PlodQuantization& quantization, std::vector<uint8_t>* out,
                   std::string* error);

}  // namespace poselod
