// SPDX-License-Identifier: MIT
#pragma once

// Checked access to glTF accessor data. Every read validates the accessor against its buffer
// view and buffer (index ranges, offsets, strides, element size, count overflow, sparse indices)
// before touching a byte, and reports what is wrong in `error`. All checks on what tinygltf hands
// over live here.
//
// AccessorWriter appends tightly packed accessors (one buffer view each, 4-byte aligned) to a
// byte buffer that becomes the output's single buffer.

#include <cstdint>
#include <string>
#include <vector>

#include <tiny_gltf.h>

namespace poselod {

// Number of components of an accessor type (1 for SCALAR ... 16 for MAT4), 0 if unknown.
int component_count(int type);
// Size in bytes of a component type, 0 if unknown.
int component_size(int component_type);

// Reads accessor `index` as floats, `count * components` values, converting integer components
// (normalized ones to [0,1] or [-1,1] as glTF says). Fails if the accessor is invalid, or its type
// is not one of `allowed_types` (e.g. {TINYGLTF_TYPE_VEC3}).
bool read_accessor_floats(const tinygltf::Model& model, int index, const std::vector<int>& allowed_types,
                          std::vector<float>* out, int* out_components, std::string* error);

// Reads an integer accessor (indices, joints) as uint32 values. Fails on float or signed
// component types.
bool read_accessor_uints(const tinygltf::Model& model, int index, const std::vector<int>& allowed_types,
                         std::vector<uint32_t>* out, int* out_components, std::string* error);

class AccessorWriter {
 public:
  // Appends an accessor with its own buffer view and returns its index in model.accessors.
  // `data` holds count * components values, converted to `component_type` (normalized integer
  // types take values in [0, 1]). For POSITION accessors pass `with_bounds` to set min and max.
  int add_floats(tinygltf::Model* model, const std::vector<float>& data, int type, int component_type, bool normalized,
                 bool with_bounds, int target);
  int add_uints(tinygltf::Model* model, const std::vector<uint32_t>& data, int type, int component_type, int target);
  // Appends raw bytes as a buffer view (images); returns its index in model.bufferViews.
  int add_bytes(tinygltf::Model* model, const unsigned char* bytes, size_t size);

  std::vector<unsigned char>& bytes() { return bytes_; }

 private:
  size_t align(size_t alignment);
  int add_view(tinygltf::Model* model, size_t offset, size_t length, int target);
  std::vector<unsigned char> bytes_;
};

}  // namespace poselod
