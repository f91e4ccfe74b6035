// SPDX-License-Identifier: MIT
#include "gltf_edit.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "gltf/gltf_io.h"
#include "procedural/piece_split.h"
#include "procedural/procedural_gltf.h"
#include "procedural/procedural_rig.h"

namespace poselod {
namespace test {

ImportedScene import_model(const tinygltf::Model& m) {
  ImportedScene s;
  std::string error;
  if (!import_scene(m, &s, &error)) FAIL(error);
  return s;
}

tinygltf::Model rig_model(const ProceduralRig& rig) {
  tinygltf::Model m;
  std::string error;
  if (!rig_to_gltf(rig, &m, &error)) FAIL(error);
  return m;
}

tinygltf::Model figure_in_pieces(size_t* pieces) {
  tinygltf::Model m = rig_model(make_figure(FigureOptions{40, 2}));
  int node = 0;
  for (size_t n = 0; n < m.nodes.size(); ++n)
    if (m.nodes[n].mesh >= 0) node = int(n);
  std::string error;
  if (!split_mesh_by_joint(&m, node, 40, pieces, &error)) FAIL(error);
  return m;
}

tinygltf::Model leg_model(size_t rings, size_t segments) {
  LegOptions o;
  o.rings = rings;
  o.segments = segments;
  return rig_model(make_leg(o));
}

std::string write_figure(const std::string& dir, size_t resolution) {
  const std::string path = dir + "/figure.glb";
  std::string error;
  if (!write_rig_gltf(make_figure(FigureOptions{resolution, 2}), path, &error)) FAIL(error);
  return path;
}

tinygltf::Model load_model(const std::string& path) {
  tinygltf::Model m;
  std::string error;
  std::vector<std::string> warnings;
  if (!load_gltf(path, &m, &error, &warnings)) FAIL(error);
  return m;
}

size_t mesh_triangles(const tinygltf::Model& m, int mesh) {
  size_t n = 0;
  for (const auto& p : m.meshes[size_t(mesh)].primitives) n += m.accessors[size_t(p.indices)].count / 3;
  return n;
}

int add_accessor(tinygltf::Model* m, const std::vector<float>& values, int type, int component_type, bool normalized) {
  const int nc = tinygltf::GetNumComponentsInType(uint32_t(type));
  const int cs = tinygltf::GetComponentSizeInBytes(uint32_t(component_type));
  std::vector<unsigned char>& data = m->buffers[0].data;
  while (data.size() % 4) data.push_back(0);
  const size_t offset = data.size();
  data.resize(offset + values.size() * size_t(cs));
  for (size_t i = 0; i < values.size(); ++i) {
    unsigned char* p = data.data() + offset + i * size_t(cs);
    const double scale = !normalized ? 1.0 : cs == 1 ? 255.0 : 65535.0;
    if (component_type == TINYGLTF_COMPONENT_TYPE_FLOAT) {
      std::memcpy(p, &values[i], 4);
    } else if (cs == 1) {
      p[0] = (unsigned char)std::lround(values[i] * scale);
    } else if (cs == 2) {
      const uint16_t u = (uint16_t)std::lround(values[i] * scale);
      std::memcpy(p, &u, 2);
    } else {
      const uint32_t u = (uint32_t)std::lround(values[i] * scale);
      std::memcpy(p, &u, 4);
    }
  }
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = values.size() * size_t(cs);
  m->bufferViews.push_back(view);
  tinygltf::Accessor a;
  a.bufferView = int(m->bufferViews.size() - 1);
  a.componentType = component_type;
  a.normalized = normalized;
  a.type = type;
  a.count = values.size() / size_t(nc);
  if (type == TINYGLTF_TYPE_VEC3 && component_type == TINYGLTF_COMPONENT_TYPE_FLOAT) {
    a.minValues = {HUGE_VAL, HUGE_VAL, HUGE_VAL};
    a.maxValues = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; i < values.size(); ++i) {
      a.minValues[i % 3] = std::min(a.minValues[i % 3], double(values[i]));
      a.maxValues[i % 3] = std::max(a.maxValues[i % 3], double(values[i]));
    }
  }
  m->accessors.push_back(a);
  return int(m->accessors.size() - 1);
}

std::vector<float> accessor_values(const tinygltf::Model& m, int index) {
  const tinygltf::Accessor& a = m.accessors[size_t(index)];
  const tinygltf::BufferView& v = m.bufferViews[size_t(a.bufferView)];
  const int nc = tinygltf::GetNumComponentsInType(uint32_t(a.type));
  const int cs = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
  const size_t stride = v.byteStride ? v.byteStride : size_t(nc * cs);
  std::vector<float> out;
  const unsigned char* base = m.buffers[size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset;
  for (size_t i = 0; i < a.count; ++i)
    for (int c = 0; c < nc; ++c) {
      const unsigned char* p = base + i * stride + size_t(c * cs);
      double x = 0;
      if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
        float f;
        std::memcpy(&f, p, 4);
        x = f;
      } else if (cs == 1) {
        x = p[0] / (a.normalized ? 255.0 : 1.0);
      } else if (cs == 2) {
        uint16_t u;
        std::memcpy(&u, p, 2);
        x = u / (a.normalized ? 65535.0 : 1.0);
      } else {
        uint32_t u;
        std::memcpy(&u, p, 4);
        x = u;
      }
      out.push_back(float(x));
    }
  return out;
}

double quantize_positions(tinygltf::Model* m, int mesh_node, int component_type, bool normalized, int bits) {
  tinygltf::Node& node = m->nodes[size_t(mesh_node)];
  REQUIRE(node.mesh >= 0);
  REQUIRE(node.skin >= 0);
  REQUIRE((component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT || component_type == TINYGLTF_COMPONENT_TYPE_SHORT));
  REQUIRE((bits >= 2 && bits <= (component_type == TINYGLTF_COMPONENT_TYPE_SHORT ? 15 : 16)));
  tinygltf::Mesh& mesh = m->meshes[size_t(node.mesh)];
  // The bounding box of all the mesh's positions; the scale is its largest side.
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const tinygltf::Primitive& p : mesh.primitives) {
    REQUIRE(p.targets.empty());
    const std::vector<float> pos = accessor_values(*m, p.attributes.at("POSITION"));
    for (size_t i = 0; i < pos.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], double(pos[i]));
      hi[i % 3] = std::max(hi[i % 3], double(pos[i]));
    }
  }
  const double scale = std::max(hi[0] - lo[0], std::max(hi[1] - lo[1], hi[2] - lo[2]));
  const double levels = double((1 << bits) - 1);
  const double step = scale / levels;
  // What a normalized component is divided by when read; the mesh node's scale undoes it.
  const double read_divisor = !normalized ? 1.0 : component_type == TINYGLTF_COMPONENT_TYPE_SHORT ? 32767.0 : 65535.0;
  const double node_scale = step * read_divisor;
  for (tinygltf::Primitive& p : mesh.primitives) {
    const std::vector<float> pos = accessor_values(*m, p.attributes.at("POSITION"));
    const size_t count = pos.size() / 3;
    tinygltf::Accessor a;
    a.componentType = component_type;
    a.normalized = normalized;
    a.type = TINYGLTF_TYPE_VEC3;
    a.count = count;
    a.minValues.assign(3, HUGE_VAL);
    a.maxValues.assign(3, -HUGE_VAL);
    // Three 16-bit components and two bytes of padding per vertex (glTF aligns vertex elements
    // to 4 bytes), as gltfpack lays them out.
    std::vector<unsigned char> bytes(count * 8, 0);
    for (size_t i = 0; i < pos.size(); ++i) {
      const long q = std::lround((double(pos[i]) - lo[i % 3]) / step);
      unsigned char* at = &bytes[(i / 3) * 8 + (i % 3) * 2];
      if (component_type == TINYGLTF_COMPONENT_TYPE_SHORT) {
        const int16_t v = int16_t(q);
        std::memcpy(at, &v, 2);
      } else {
        const uint16_t v = uint16_t(q);
        std::memcpy(at, &v, 2);
      }
      a.minValues[i % 3] = std::min(a.minValues[i % 3], double(q) / read_divisor);
      a.maxValues[i % 3] = std::max(a.maxValues[i % 3], double(q) / read_divisor);
    }
    std::vector<unsigned char>& data = m->buffers[0].data;
    while (data.size() % 4) data.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = data.size();
    view.byteLength = bytes.size();
    view.byteStride = 8;
    data.insert(data.end(), bytes.begin(), bytes.end());
    m->bufferViews.push_back(view);
    a.bufferView = int(m->bufferViews.size() - 1);
    m->accessors.push_back(a);
    p.attributes["POSITION"] = int(m->accessors.size() - 1);
  }
  // The dequantization D = T(lo) * S(node_scale) folded into every inverse bind matrix (IBM * D:
  // the offset goes through the IBM's linear part, then its linear part is scaled).
  tinygltf::Skin& skin = m->skins[size_t(node.skin)];
  REQUIRE(skin.inverseBindMatrices >= 0);
  std::vector<float> ibm = accessor_values(*m, skin.inverseBindMatrices);
  for (size_t j = 0; j < ibm.size() / 16; ++j) {
    float* c = &ibm[j * 16];  // column-major
    for (int r = 0; r < 3; ++r) c[12 + r] += float(lo[0] * c[0 + r] + lo[1] * c[4 + r] + lo[2] * c[8 + r]);
    for (int k = 0; k < 12; ++k) c[k] = float(c[k] * node_scale);
  }
  skin.inverseBindMatrices = add_accessor(m, ibm, TINYGLTF_TYPE_MAT4, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
  // The mesh moves to a new, unnamed child node whose transform is D.
  tinygltf::Node child;
  child.mesh = node.mesh;
  child.skin = node.skin;
  child.translation = {lo[0], lo[1], lo[2]};
  child.scale = {node_scale, node_scale, node_scale};
  node.mesh = -1;
  node.skin = -1;
  m->nodes.push_back(child);  // `node` is not used past here: push_back may move it
  m->nodes[size_t(mesh_node)].children.push_back(int(m->nodes.size() - 1));
  for (std::vector<std::string>* list : {&m->extensionsUsed, &m->extensionsRequired})
    if (std::find(list->begin(), list->end(), "KHR_mesh_quantization") == list->end())
      list->push_back("KHR_mesh_quantization");
  return step;
}

void expand_indices(tinygltf::Model* m) {
  for (tinygltf::Mesh& mesh : m->meshes)
    for (tinygltf::Primitive& p : mesh.primitives) {
      if (p.indices < 0) continue;
      const std::vector<float> idx = accessor_values(*m, p.indices);
      for (auto& kv : p.attributes) {
        const tinygltf::Accessor a = m->accessors[size_t(kv.second)];
        const int nc = tinygltf::GetNumComponentsInType(uint32_t(a.type));
        const std::vector<float> v = accessor_values(*m, kv.second);
        std::vector<float> expanded;
        for (float i : idx)
          for (int c = 0; c < nc; ++c) expanded.push_back(v[size_t(i) * size_t(nc) + size_t(c)]);
        kv.second = add_accessor(m, expanded, a.type, a.componentType, a.normalized);
      }
      p.indices = -1;
    }
}

void merge_models(tinygltf::Model* a, const tinygltf::Model& b) {
  const int nodes = int(a->nodes.size()), meshes = int(a->meshes.size()), skins = int(a->skins.size());
  const int materials = int(a->materials.size()), accessors = int(a->accessors.size());
  const int views = int(a->bufferViews.size());
  std::vector<unsigned char>& data = a->buffers[0].data;
  while (data.size() % 16) data.push_back(0);
  const size_t offset = data.size();
  data.insert(data.end(), b.buffers[0].data.begin(), b.buffers[0].data.end());
  for (tinygltf::BufferView v : b.bufferViews) {
    v.byteOffset += offset;
    a->bufferViews.push_back(v);
  }
  for (tinygltf::Accessor x : b.accessors) {
    x.bufferView += views;
    a->accessors.push_back(x);
  }
  for (tinygltf::Material x : b.materials) a->materials.push_back(x);
  for (tinygltf::Mesh x : b.meshes) {
    for (auto& p : x.primitives) {
      for (auto& kv : p.attributes) kv.second += accessors;
      if (p.indices >= 0) p.indices += accessors;
      if (p.material >= 0) p.material += materials;
    }
    a->meshes.push_back(x);
  }
  for (tinygltf::Skin x : b.skins) {
    for (int& j : x.joints) j += nodes;
    if (x.inverseBindMatrices >= 0) x.inverseBindMatrices += accessors;
    if (x.skeleton >= 0) x.skeleton += nodes;
    a->skins.push_back(x);
  }
  for (tinygltf::Node x : b.nodes) {
    for (int& c : x.children) c += nodes;
    if (x.mesh >= 0) x.mesh += meshes;
    if (x.skin >= 0) x.skin += skins;
    a->nodes.push_back(x);
  }
  for (tinygltf::Animation x : b.animations) {
    for (auto& s : x.samplers) s.input += accessors, s.output += accessors;
    for (auto& c : x.channels) c.target_node += nodes;
    a->animations.push_back(x);
  }
  for (int r : b.scenes[0].nodes) a->scenes[0].nodes.push_back(r + nodes);
}

}  // namespace test
}  // namespace poselod
