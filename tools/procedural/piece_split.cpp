// SPDX-License-Identifier: MIT
#include "piece_split.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <vector>

#include "gltf/gltf_accessors.h"

namespace poselod {
namespace {

// The triangles of each piece, by dominant joint, small pieces merged into the next joint's.
std::vector<std::vector<uint32_t>> pieces_by_joint(const std::vector<uint32_t>& indices, const std::vector<uint32_t>& joints,
                                                   const std::vector<float>& weights, size_t min_triangles) {
  std::map<uint32_t, std::vector<uint32_t>> by_joint;
  for (uint32_t t = 0; t < indices.size() / 3; ++t) {
    std::map<uint32_t, float> sum;
    for (int c = 0; c < 3; ++c)
      for (int s = 0; s < 4; ++s) sum[joints[indices[t * 3 + c] * 4 + s]] += weights[indices[t * 3 + c] * 4 + s];
    uint32_t best = sum.begin()->first;
    for (const auto& [j, w] : sum)
      if (w > sum[best]) best = j;
    by_joint[best].push_back(t);
  }
  std::vector<std::vector<uint32_t>> out;
  std::vector<uint32_t> carry;
  for (auto& [j, tris] : by_joint) {
    carry.insert(carry.end(), tris.begin(), tris.end());
    if (carry.size() >= min_triangles) out.push_back(std::move(carry)), carry.clear();
  }
  if (!carry.empty()) {
    if (out.empty()) out.push_back(carry);
    else out.back().insert(out.back().end(), carry.begin(), carry.end());
  }
  for (auto& p : out) std::sort(p.begin(), p.end());
  return out;
}

// A new accessor of `m` holding the elements `elements` of accessor `from` of `source` (the model
// as it was before the split, so that appending to m's buffer 0 never moves what is read),
// copied byte for byte into buffer 0 with its own view.
int copy_elements(const tinygltf::Model& source_model, int from, const std::vector<uint32_t>& elements, bool bounds,
                  tinygltf::Model* m) {
  const tinygltf::Accessor& a = source_model.accessors[size_t(from)];
  const tinygltf::BufferView& view = source_model.bufferViews[size_t(a.bufferView)];
  const size_t element = size_t(component_count(a.type)) * size_t(component_size(a.componentType));
  const size_t stride = view.byteStride ? view.byteStride : element;
  const std::vector<unsigned char>& source = source_model.buffers[size_t(view.buffer)].data;
  std::vector<unsigned char>& data = m->buffers[0].data;
  while (data.size() % 4) data.push_back(0);
  tinygltf::BufferView out_view;
  out_view.buffer = 0;
  out_view.byteOffset = data.size();
  out_view.byteLength = elements.size() * element;
  out_view.target = view.target;
  for (uint32_t e : elements) {
    const unsigned char* p = source.data() + view.byteOffset + a.byteOffset + size_t(e) * stride;
    data.insert(data.end(), p, p + element);
  }
  m->bufferViews.push_back(out_view);
  tinygltf::Accessor out = a;
  out.bufferView = int(m->bufferViews.size() - 1);
  out.byteOffset = 0;
  out.count = elements.size();
  if (bounds) {
    std::vector<float> f(elements.size() * 3);
    for (size_t i = 0; i < elements.size(); ++i)
      std::memcpy(&f[i * 3], data.data() + out_view.byteOffset + i * element, 12);
    out.minValues = {HUGE_VAL, HUGE_VAL, HUGE_VAL};
    out.maxValues = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; i < f.size(); ++i) {
      out.minValues[i % 3] = std::min(out.minValues[i % 3], double(f[i]));
      out.maxValues[i % 3] = std::max(out.maxValues[i % 3], double(f[i]));
    }
  }
  m->accessors.push_back(out);
  return int(m->accessors.size() - 1);
}

// The piece's primitive: its vertices in order of first use, its triangles renumbered.
tinygltf::Primitive piece_primitive(const tinygltf::Model& source, const tinygltf::Primitive& whole,
                                    const std::vector<uint32_t>& indices, const std::vector<uint32_t>& triangles,
                                    tinygltf::Model* m) {
  std::map<uint32_t, uint32_t> remap;
  std::vector<uint32_t> used, local;
  for (uint32_t t : triangles)
    for (int c = 0; c < 3; ++c) {
      const uint32_t v = indices[t * 3 + c];
      auto it = remap.emplace(v, uint32_t(used.size())).first;
      if (it->second == used.size()) used.push_back(v);
      local.push_back(it->second);
    }
  tinygltf::Primitive p = whole;
  for (auto& [name, accessor] : p.attributes) accessor = copy_elements(source, accessor, used, name == "POSITION", m);
  tinygltf::Accessor ia;
  std::vector<unsigned char>& data = m->buffers[0].data;
  while (data.size() % 4) data.push_back(0);
  tinygltf::BufferView iv;
  iv.buffer = 0;
  iv.byteOffset = data.size();
  iv.byteLength = local.size() * 4;
  iv.target = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
  const unsigned char* bytes = reinterpret_cast<const unsigned char*>(local.data());
  data.insert(data.end(), bytes, bytes + local.size() * 4);
  m->bufferViews.push_back(iv);
  ia.bufferView = int(m->bufferViews.size() - 1);
  ia.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  ia.type = TINYGLTF_TYPE_SCALAR;
  ia.count = local.size();
  m->accessors.push_back(ia);
  p.indices = int(m->accessors.size() - 1);
  return p;
}

}  // namespace

bool split_mesh_by_joint(tinygltf::Model* model, int node, size_t min_triangles, size_t* pieces, std::string* error) {
  if (node < 0 || size_t(node) >= model->nodes.size() || model->nodes[size_t(node)].mesh < 0) {
    *error = "split_mesh_by_joint: node " + std::to_string(node) + " has no mesh";
    return false;
  }
  const tinygltf::Mesh whole = model->meshes[size_t(model->nodes[size_t(node)].mesh)];
  if (whole.primitives.size() != 1 || whole.primitives[0].indices < 0 || !whole.primitives[0].targets.empty() ||
      !whole.primitives[0].attributes.count("JOINTS_0") || !whole.primitives[0].attributes.count("WEIGHTS_0") ||
      model->buffers.empty()) {
    *error = "split_mesh_by_joint: the mesh needs one indexed primitive with JOINTS_0 and WEIGHTS_0, no targets";
    return false;
  }
  const tinygltf::Primitive& prim = whole.primitives[0];
  std::vector<uint32_t> indices, joints;
  std::vector<float> weights;
  int components = 0;
  if (!read_accessor_uints(*model, prim.indices, {TINYGLTF_TYPE_SCALAR}, &indices, &components, error) ||
      !read_accessor_uints(*model, prim.attributes.at("JOINTS_0"), {TINYGLTF_TYPE_VEC4}, &joints, &components, error) ||
      !read_accessor_floats(*model, prim.attributes.at("WEIGHTS_0"), {TINYGLTF_TYPE_VEC4}, &weights, &components, error))
    return false;
  tinygltf::Model m = *model;
  const std::vector<std::vector<uint32_t>> parts = pieces_by_joint(indices, joints, weights, std::max<size_t>(min_triangles, 1));
  int parent = -1;
  for (size_t n = 0; n < m.nodes.size(); ++n)
    if (std::find(m.nodes[n].children.begin(), m.nodes[n].children.end(), node) != m.nodes[n].children.end()) parent = int(n);
  for (size_t k = 0; k < parts.size(); ++k) {
    tinygltf::Mesh mesh = whole;
    mesh.name = whole.name + "_piece" + std::to_string(k);
    mesh.primitives = {piece_primitive(*model, prim, indices, parts[k], &m)};
    if (k == 0) {
      m.meshes[size_t(m.nodes[size_t(node)].mesh)] = mesh;
      continue;
    }
    m.meshes.push_back(mesh);
    tinygltf::Node n = m.nodes[size_t(node)];
    n.name += "_piece" + std::to_string(k);
    n.mesh = int(m.meshes.size() - 1);
    n.children.clear();
    m.nodes.push_back(n);
    const int index = int(m.nodes.size() - 1);
    if (parent >= 0) m.nodes[size_t(parent)].children.push_back(index);
    else m.scenes[size_t(std::max(m.defaultScene, 0))].nodes.push_back(index);
  }
  m.buffers[0].uri.clear();
  *model = std::move(m);
  *pieces = parts.size();
  return true;
}

}  // namespace poselod
