// SPDX-License-Identifier: MIT
#pragma once

// Test characters made of many pieces: cuts one skinned glTF mesh into separately meshed pieces,
// one per dominant joint (the joint with the most weight over a triangle's corners), each piece
// its own mesh on its own node with the same skin, material and vertex data (the vertices it
// uses, copied byte for byte). Neighbouring pieces meet along open borders whose vertices
// coincide, as body parts exported as separate meshes do.

#include <cstddef>
#include <string>

#include <tiny_gltf.h>

namespace poselod {

// Splits the mesh of node `node` (one indexed triangle primitive with JOINTS_0 and WEIGHTS_0, no
// morph targets) into pieces of at least `min_triangles` triangles (smaller ones join the piece
// of the joint listed next in the skin). The node keeps the first piece; the others go on new
// nodes beside it (same parent, or scene roots). Buffers are appended to, never rewritten; the
// model is left as it was on failure. `*pieces` gets the number of pieces.
bool split_mesh_by_joint(tinygltf::Model* model, int node, size_t min_triangles, size_t* pieces, std::string* error);

}  // namespace poselod
