// SPDX-License-Identifier: MIT
#pragma once

// Internal to import_scene (gltf_import.cpp): reading one glTF mesh into a MeshSource
// (gltf_read_mesh.cpp). What it refuses and what it warns about: gltf_import.h.

#include <string>

#include <tiny_gltf.h>

#include "gltf_import.h"

namespace poselod {
namespace internal {

// How messages name glTF mesh MESH: "mesh 3" or "mesh 3 'Body'".
std::string mesh_label(const tinygltf::Model& model, int mesh);

// Reads glTF mesh MESH_INDEX, instanced with skin SKIN_INDEX of SCENE's skeleton (-1: a static
// mesh), into OUT: its triangle primitives merged into OUT->geometry, one slot each, its points
// and lines in OUT->untouched_primitives; warnings go to SCENE->warnings. No slot when the mesh
// has no triangle primitive. False with a message naming the mesh on bad content.
bool read_mesh(const tinygltf::Model& model, int mesh_index, int skin_index, ImportedScene* scene, MeshSource* out,
               std::string* error);

}  // namespace internal
}  // namespace poselod
