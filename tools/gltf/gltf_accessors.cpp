// SPDX-License-Identifier: MIT
#include "gltf_accessors.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace poselod {
namespace {

const char* type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
  }
  return "unknown";
}

// Checks one buffer view range and returns a pointer to its first byte.
bool view_bytes(const tinygltf::Model& model, int view_index, const std::string& what, const unsigned char** out,
                size_t* out_length, size_t* out_stride, std::string* error) {
  if (view_index < 0 || size_t(view_index) >= model.bufferViews.size()) {
    *error = what + " refers to buffer view " + std::to_string(view_index) + ", which does not exist";
    return false;
  }
  const tinygltf::BufferView& view = model.bufferViews[size_t(view_index)];
  if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size()) {
    *error = what + ": buffer view " + std::to_string(view_index) + " refers to a missing buffer";
    return false;
  }
  const std::vector<unsigned char>& data = model.buffers[size_t(view.buffer)].data;
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
    *error = what + ": buffer view " + std::to_string(view_index) + " (offset " + std::to_string(view.byteOffset) +
             ", length " + std::to_string(view.byteLength) + ") runs past the end of its buffer (" +
             std::to_string(data.size()) + " bytes)";
    return false;
  }
  *out = data.data() + view.byteOffset;
  *out_length = view.byteLength;
  *out_stride = view.byteStride;
  return true;
}

double component_value(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const int8_t v = int8_t(p[0]);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
  return 0;
}

// Validates the accessor and gathers its values as doubles (dense, with sparse substitution).
bool read_accessor(const tinygltf::Model& model, int index, const std::vector<int>& allowed_types, bool integer_only,
                   std::vector<double>* out, int* out_components, std::string* error) {
  const std::string what = "accessor " + std::to_string(index);
  if (index < 0 || size_t(index) >= model.accessors.size()) {
    *error = "accessor " + std::to_string(index) + " does not exist";
    return false;
  }
  const tinygltf::Accessor& a = model.accessors[size_t(index)];
  if (std::find(allowed_types.begin(), allowed_types.end(), a.type) == allowed_types.end()) {
    *error = what + " has type " + type_name(a.type) + ", which is not allowed here";
    return false;
  }
  const int nc = component_count(a.type), cs = component_size(a.componentType);
  if (nc == 0 || cs == 0) {
    *error = what + " has an unknown component type " + std::to_string(a.componentType);
    return false;
  }
  if (integer_only && (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT || a.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
                       a.componentType == TINYGLTF_COMPONENT_TYPE_SHORT)) {
    *error = what + " must have an unsigned integer component type";
    return false;
  }
  if (a.count == 0) {
    *error = what + " has count 0";
    return false;
  }
  const size_t count = a.count;
  const size_t element = size_t(nc) * size_t(cs);
  // Guard count * components against overflow and absurd sizes before allocating.
  constexpr size_t kMaxValues = size_t(1) << 31;
  if (count > kMaxValues / size_t(nc)) {
    *error = what + " has an impossible count " + std::to_string(count);
    return false;
  }
  if (a.bufferView >= 0) {
    const unsigned char* base;
    size_t length, stride;
    if (!view_bytes(model, a.bufferView, what, &base, &length, &stride, error)) return false;
    if (stride != 0 && (stride < element || stride > 252 || stride % 4 != 0)) {
      *error = what + ": byte stride " + std::to_string(stride) + " is invalid for " + std::to_string(element) +
               "-byte elements";
      return false;
    }
    const size_t step = stride ? stride : element;
    if (a.byteOffset > length || (count - 1) > (length - a.byteOffset) / step ||
        (count - 1) * step + element > length - a.byteOffset) {
      *error = what + " (offset " + std::to_string(a.byteOffset) + ", " + std::to_string(count) + " elements of " +
               std::to_string(element) + " bytes, stride " + std::to_string(step) + ") runs past the end of buffer view " +
               std::to_string(a.bufferView) + " (" + std::to_string(length) + " bytes)";
      return false;
    }
    if (a.byteOffset % size_t(cs) != 0) {
      *error = what + ": byte offset is not a multiple of its component size";
      return false;
    }
    out->assign(count * size_t(nc), 0.0);  // only once the data is known to be there
    const unsigned char* p = base + a.byteOffset;
    for (size_t i = 0; i < count; ++i)
      for (int c = 0; c < nc; ++c)
        (*out)[i * size_t(nc) + size_t(c)] = component_value(p + i * step + size_t(c) * size_t(cs), a.componentType, a.normalized);
  }
  // Without a buffer view the accessor is all zeros (then overridden by any sparse values); its
  // size is bounded by kMaxValues and by the memory budget checked before import.
  if (a.bufferView < 0) out->assign(count * size_t(nc), 0.0);
  if (a.sparse.isSparse) {
    const size_t n = size_t(a.sparse.count);
    if (a.sparse.count <= 0 || n > count) {
      *error = what + ": sparse count " + std::to_string(a.sparse.count) + " is invalid";
      return false;
    }
    const unsigned char *ib, *vb;
    size_t il, vl, is, vs;
    if (!view_bytes(model, a.sparse.indices.bufferView, what + " sparse indices", &ib, &il, &is, error)) return false;
    if (!view_bytes(model, a.sparse.values.bufferView, what + " sparse values", &vb, &vl, &vs, error)) return false;
    const int ics = component_size(a.sparse.indices.componentType);
    if (ics == 0 || a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
      *error = what + ": sparse indices have an invalid component type";
      return false;
    }
    const size_t ioff = size_t(a.sparse.indices.byteOffset), voff = size_t(a.sparse.values.byteOffset);
    if (ioff > il || n > (il - ioff) / size_t(ics) || voff > vl || n > (vl - voff) / element) {
      *error = what + ": sparse data runs past the end of its buffer view";
      return false;
    }
    for (size_t k = 0; k < n; ++k) {
      const double idx = component_value(ib + ioff + k * size_t(ics), a.sparse.indices.componentType, false);
      if (!(idx >= 0 && idx < double(count))) {
        *error = what + ": sparse index " + std::to_string(size_t(idx)) + " is out of range";
        return false;
      }
      for (int c = 0; c < nc; ++c)
        (*out)[size_t(idx) * size_t(nc) + size_t(c)] =
            component_value(vb + voff + k * element + size_t(c) * size_t(cs), a.componentType, a.normalized);
    }
  }
  *out_components = nc;
  return true;
}

}  // namespace

int component_count(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
  }
  return 0;
}

int component_size(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return 4;
  }
  return 0;
}

bool read_accessor_floats(const tinygltf::Model& model, int index, const std::vector<int>& allowed_types,
                          std::vector<float>* out, int* out_components, std::string* error) {
  std::vector<double> values;
  if (!read_accessor(model, index, allowed_types, false, &values, out_components, error)) return false;
  out->resize(values.size());
  for (size_t i = 0; i < values.size(); ++i) (*out)[i] = float(values[i]);
  return true;
}

bool read_accessor_uints(const tinygltf::Model& model, int index, const std::vector<int>& allowed_types,
                         std::vector<uint32_t>* out, int* out_components, std::string* error) {
  std::vector<double> values;
  if (!read_accessor(model, index, allowed_types, true, &values, out_components, error)) return false;
  out->resize(values.size());
  for (size_t i = 0; i < values.size(); ++i) (*out)[i] = uint32_t(values[i]);
  return true;
}

int AccessorWriter::add_view(tinygltf::Model* model, size_t offset, size_t length, int target) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = length;
  view.target = target;
  model->bufferViews.push_back(view);
  return int(model->bufferViews.size() - 1);
}

size_t AccessorWriter::align(size_t alignment) {
  while (bytes_.size() % alignment) bytes_.push_back(0);
  return bytes_.size();
}

int AccessorWriter::add_bytes(tinygltf::Model* model, const unsigned char* bytes, size_t size) {
  const size_t offset = align(4);
  bytes_.insert(bytes_.end(), bytes, bytes + size);
  return add_view(model, offset, size, 0);
}

int AccessorWriter::add_floats(tinygltf::Model* model, const std::vector<float>& data, int type, int component_type,
                               bool normalized, bool with_bounds, int target) {
  const int nc = component_count(type), cs = component_size(component_type);
  const size_t count = data.size() / size_t(nc);
  const size_t offset = align(4);
  bytes_.resize(offset + count * size_t(nc) * size_t(cs));
  unsigned char* p = bytes_.data() + offset;
  for (size_t i = 0; i < data.size(); ++i) {
    // Values are clamped to the component type's range (non-finite ones written as 0), so every
    // conversion below is defined.
    const float v = std::isfinite(data[i]) ? data[i] : 0.0f;
    switch (component_type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(p + i * 4, &v, 4); break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        const double s = normalized ? 255.0 : 1.0;
        p[i] = uint8_t(std::lround(std::min(std::max(double(v) * s, 0.0), 255.0)));
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        const double s = normalized ? 65535.0 : 1.0;
        const uint16_t u = uint16_t(std::lround(std::min(std::max(double(v) * s, 0.0), 65535.0)));
        std::memcpy(p + i * 2, &u, 2);
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const double s = normalized ? 127.0 : 1.0;
        p[i] = uint8_t(int8_t(std::lround(std::min(std::max(double(v) * s, -128.0), 127.0))));
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        const double s = normalized ? 32767.0 : 1.0;
        const int16_t u = int16_t(std::lround(std::min(std::max(double(v) * s, -32768.0), 32767.0)));
        std::memcpy(p + i * 2, &u, 2);
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        const uint32_t u = uint32_t(std::min(std::max(0.0, std::round(double(v))), 4294967295.0));
        std::memcpy(p + i * 4, &u, 4);
        break;
      }
    }
  }
  tinygltf::Accessor a;
  a.bufferView = add_view(model, offset, bytes_.size() - offset, target);
  a.byteOffset = 0;
  a.componentType = component_type;
  a.normalized = normalized;
  a.count = count;
  a.type = type;
  if (with_bounds && count > 0) {
    a.minValues.assign(size_t(nc), std::numeric_limits<double>::infinity());
    a.maxValues.assign(size_t(nc), -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < count; ++i)
      for (int c = 0; c < nc; ++c) {
        const double v = data[i * size_t(nc) + size_t(c)];
        a.minValues[size_t(c)] = std::min(a.minValues[size_t(c)], v);
        a.maxValues[size_t(c)] = std::max(a.maxValues[size_t(c)], v);
      }
  }
  model->accessors.push_back(a);
  return int(model->accessors.size() - 1);
}

int AccessorWriter::add_uints(tinygltf::Model* model, const std::vector<uint32_t>& data, int type, int component_type,
                              int target) {
  const int nc = component_count(type), cs = component_size(component_type);
  const size_t count = data.size() / size_t(nc);
  const size_t offset = align(4);
  bytes_.resize(offset + data.size() * size_t(cs));
  unsigned char* p = bytes_.data() + offset;
  for (size_t i = 0; i < data.size(); ++i) {
    const uint32_t v = data[i];
    if (cs == 1) {
      p[i] = uint8_t(v);
    } else if (cs == 2) {
      const uint16_t u = uint16_t(v);
      std::memcpy(p + i * 2, &u, 2);
    } else {
      std::memcpy(p + i * 4, &v, 4);
    }
  }
  tinygltf::Accessor a;
  a.bufferView = add_view(model, offset, bytes_.size() - offset, target);
  a.componentType = component_type;
  a.count = count;
  a.type = type;
  model->accessors.push_back(a);
  return int(model->accessors.size() - 1);
}

}  // namespace poselod
