// SPDX-License-Identifier: MIT
#pragma once

// export_scene: the input model with each simplified mesh's triangle primitives replaced.
//
// Everything else is kept: nodes (same names and hierarchy), skins and inverse bind matrices,
// animations, materials, textures and samplers, cameras, extensions and extras. Each replaced
// primitive keeps its material, mode becomes TRIANGLES, and gets new accessors for exactly the
// attributes it had: POSITION (with min/max), NORMAL, TANGENT, TEXCOORD_n, COLOR_n as floats,
// custom attributes in their own component type, JOINTS_n in their own type (unsigned short when
// a joint index no longer fits a byte), WEIGHTS_n in their own type, quantized so each vertex's
// weights sum exactly to the type's maximum; morph targets likewise; indices as unsigned short
// when the vertices fit, else unsigned int.
//
// The output has one buffer: the bytes of every buffer view still referenced (accessors,
// sparse data, images), then the new data. Images given by URI (data: or a file next to the
// input) are embedded as buffer views, so the output stands alone. Buffer views and accessors
// that nothing references any more (the replaced geometry) are dropped and indices remapped.

#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "gltf_import.h"

namespace poselod {

// `simplified[i]` replaces scene.meshes[i].geometry; its material ids are slot indices. With
// `removed`, a mesh i with removed[i] set is left out: its glTF mesh is dropped (the other meshes'
// indices follow) and the nodes that drew it keep their place but lose their mesh and skin.
bool export_scene(const tinygltf::Model& input, const ImportedScene& scene, const std::vector<SkinnedMesh>& simplified,
                  tinygltf::Model* out, std::string* error, std::vector<std::string>* warnings,
                  const std::vector<uint8_t>* removed = nullptr);

// A glTF LOD chain: the input model unchanged (its meshes are LOD 0), plus for every mesh i the
// levels `lods[i]` (finest first) as new meshes "<name>_LOD<k>" written like export_scene's,
// and for every default-scene node instancing mesh i a detached node per level (same skin and
// transform, outside the hierarchy) listed in the node's MSFT_lod extension, with
// extras.MSFT_screencoverage = coverage[i] (lods[i].size() + 1 values, the last usually 0) and
// extras.poselod_lod_errors = errors[i] (lods[i].size() + 1 values, model units: each level's
// pose-aware error measured at bake, 0 for the full mesh; viewers show it, engines may select by it).
// A level with no triangles leaves the mesh out: its node has no mesh, skin or weights. Meshes
// with no levels are left as they are.
bool export_lod_chain(const tinygltf::Model& input, const ImportedScene& scene,
                      const std::vector<std::vector<SkinnedMesh>>& lods, const std::vector<std::vector<double>>& coverage,
                      const std::vector<std::vector<double>>& errors, tinygltf::Model* out, std::string* error, std::vector<std::string>* warnings);

// Moves every buffer view into a single buffer made of the still-referenced input bytes followed
// by `appended` (whose views carry buffer index -1 and offsets into `appended`), drops what
// nothing references and remaps indices. Used by export_scene and by writers that build models.
bool pack_buffers(tinygltf::Model* model, const std::vector<unsigned char>& appended, std::string* error,
                  std::vector<std::string>* warnings);

}  // namespace poselod
