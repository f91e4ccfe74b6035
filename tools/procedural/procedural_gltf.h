// SPDX-License-Identifier: MIT
#pragma once

// Writes a ProceduralRig as a skinned glTF 2.0 file (.glb, or .gltf JSON): the joints as nodes,
// one mesh node with the skin, one material, and the rig's clips as animations.

#include <string>

#include <tiny_gltf.h>

#include "procedural_rig.h"

namespace poselod {

bool rig_to_gltf(const ProceduralRig& rig, tinygltf::Model* out, std::string* error);
bool write_rig_gltf(const ProceduralRig& rig, const std::string& path, std::string* error);

}  // namespace poselod
