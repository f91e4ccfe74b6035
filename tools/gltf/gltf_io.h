// SPDX-License-Identifier: MIT
#pragma once

// Reading and writing glTF files with tinygltf.
//
// load_gltf: .glb or .gltf. Images are kept as their encoded bytes (no decoding, no re-encoding:
// a JPEG stays the same JPEG). External resources (buffers, images) must lie inside the input
// file's folder; URIs that reach outside it (.., absolute paths, symlinks out) are refused.
// Refuses files that require or use geometry compression this tool cannot simplify
// (KHR_draco_mesh_compression, EXT_meshopt_compression). Errors name the file and the problem.
//
// save_gltf: .glb (binary, one buffer in the BIN chunk) or, for a path ending in ".gltf", JSON
// with the buffer embedded as a data URI. The file is written to a temporary name in the target
// folder, flushed and renamed into place: a failed write leaves any previous file untouched.

#include <string>
#include <vector>

#include <tiny_gltf.h>

namespace poselod {

bool load_gltf(const std::string& path, tinygltf::Model* out, std::string* error, std::vector<std::string>* warnings);
bool save_gltf(const tinygltf::Model& model, const std::string& path, std::string* error);

// Writes `bytes` to `path` through a temporary file in the same folder and a rename.
bool write_file_atomic(const std::string& path, const std::string& bytes, std::string* error);

}  // namespace poselod
