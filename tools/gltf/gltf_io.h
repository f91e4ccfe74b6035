// SPDX-License-Identifier: MIT
#pragma once

// Reading and writing glTF files with tinygltf.
//
// load_gltf: .glb or .gltf. Images are kept as their encoded bytes (no decoding, no re-encoding:
// a JPEG stays the same JPEG). External resources (buffers, images) must lie inside the input
// file's folder; URIs that reach outside it (.., absolute paths, symlinks out) are refused.
// Before tinygltf parses anything, the file is checked as the glTF 2.0 spec asks of a loader
// (docs/gltf_input.md lists every rule): a JSON object or a .glb whose header length matches the
// file; asset.version 2.x and asset.minVersion at most 2.0; every extensionsRequired entry also in
// extensionsUsed and one this tool implements or carries unchanged (supported_required_extension);
// no geometry compression, required or only used (KHR_draco_mesh_compression,
// EXT_meshopt_compression, KHR_meshopt_compression: the message says how to decompress); every
// mesh with at least one primitive and every primitive with attributes; every animation with
// channels and samplers, every skin with joints; and nothing that tinygltf leaves out without an
// error (a primitive or an animation channel it cannot read). Errors name the file and the
// problem on one line; input text they quote is passed through printable_text.
//
// save_gltf: .glb (binary, one buffer in the BIN chunk) or, for a path ending in ".gltf", JSON
// with the buffer embedded as a data URI. A model glTF does not allow (a mesh without primitives,
// an animation without channels or samplers, a skin without joints) is refused, never written.
// The file is written to a temporary name in the target folder, flushed and renamed into place:
// a failed write leaves any previous file untouched.

#include <cstddef>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "files/staged_files.h"  // the glTF outputs go through it; callers use it too

namespace poselod {

bool load_gltf(const std::string& path, tinygltf::Model* out, std::string* error, std::vector<std::string>* warnings);
// The same from bytes in memory (.glb when they start with "glTF", else JSON); `name` is used in
// messages. Every external resource is refused (data URIs are fine).
bool load_gltf_memory(const unsigned char* data, size_t size, const std::string& name, tinygltf::Model* out,
                      std::string* error, std::vector<std::string>* warnings);
bool save_gltf(const tinygltf::Model& model, const std::string& path, std::string* error);

// Whether a file may list `extension` in extensionsRequired: poselod reads it (KHR_mesh_quantization:
// accessors of any component type, normalized or not) or carries what it affects unchanged
// (materials, textures, images, lights, metadata, instancing, LOD chains). The list and the
// reasons are in gltf_io.cpp and docs/gltf_input.md.
bool supported_required_extension(const std::string& extension);

// `text` fit for a one-line message: printable ASCII and well-formed UTF-8 of printable characters
// are kept, every other byte (control characters, newlines, bytes that are not UTF-8) becomes
// \xNN. At most `max_bytes` of output (then "..."). Text already made printable is unchanged.
std::string printable_text(const std::string& text, size_t max_bytes = size_t(-1));

// The glTF as the bytes save_gltf would write (.glb, or JSON for a path ending in ".gltf").
bool serialize_gltf(const tinygltf::Model& model, const std::string& path, std::string* out, std::string* error);


}  // namespace poselod
