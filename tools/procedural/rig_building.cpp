// SPDX-License-Identifier: MIT
#include "procedural/rig_building.h"

#include <algorithm>
#include <cmath>

#include "poselod/base/affine.h"

namespace poselod {
namespace procedural {

Skeleton build_skeleton(const std::vector<JointSpec>& specs, const std::string& skin_name) {
  Skeleton skeleton;
  const size_t n = specs.size();
  skeleton.nodes.resize(n);
  std::vector<Affine3> global(n);
  Skin skin;
  skin.name = skin_name;
  for (size_t i = 0; i < n; ++i) {
    SkeletonNode& node = skeleton.nodes[i];
    node.name = specs[i].name;
    node.parent = specs[i].parent;
    const V3 parent_position = node.parent >= 0 ? specs[size_t(node.parent)].position : V3{};
    const V3 t = specs[i].position - parent_position;
    node.rest.t[0] = t.x;
    node.rest.t[1] = t.y;
    node.rest.t[2] = t.z;
    node.has_matrix = false;
    node.rest_matrix = node.rest.matrix();
    global[i] = node.parent >= 0 ? global[size_t(node.parent)] * node.rest_matrix : node.rest_matrix;
    skin.joints.push_back(uint32_t(i));
    skin.inverse_bind.push_back(inverse(global[i]));
  }
  skeleton.skins.push_back(std::move(skin));
  skeleton.finalize();
  return skeleton;
}

bool heavier(const Influence& a, const Influence& b) {
  if (a.weight != b.weight) return a.weight > b.weight;
  return a.joint < b.joint;
}

void prepare_influences(SkinnedMesh* mesh, uint16_t joint_count, size_t vertex_count) {
  mesh->influence_count = 4;
  mesh->joint_count = joint_count;
  for (uint32_t s = 0; s < 4; ++s) {
    mesh->joints[s].assign(vertex_count, 0);
    mesh->weights[s].assign(vertex_count, 0.0f);
  }
}

void store_influences(std::vector<Influence> list, double drop_below, size_t v, SkinnedMesh* mesh) {
  std::sort(list.begin(), list.end(), heavier);
  const double fifth = list.size() > 4 ? list[4].weight : 0.0;
  if (list.size() > 4) list.resize(4);
  double sum = 0;
  for (const Influence& inf : list) sum += inf.weight;
  const double cut = std::max(fifth, drop_below * sum);
  size_t kept = 0;
  for (const Influence& inf : list)
    if (kept == 0 || inf.weight > cut) list[kept++] = {inf.joint, inf.weight - cut};  // sorted: a prefix
  list.resize(kept);
  if (!(list[0].weight > 0)) list[0].weight = 1;  // the heaviest always stays (ties at the cut)
  sum = 0;
  for (const Influence& inf : list) sum += inf.weight;
  float rest = 0;
  for (size_t s = 1; s < list.size(); ++s) {
    const float w = float(list[s].weight / sum);
    mesh->joints[s][v] = list[s].joint;
    mesh->weights[s][v] = w;
    rest += w;
  }
  mesh->joints[0][v] = list[0].joint;
  mesh->weights[0][v] = 1.0f - rest;
  // The rounding adjustment may reorder near-ties: restore the descending order.
  for (size_t s = 1; s < list.size(); ++s)
    for (size_t m = s; m > 0 && (mesh->weights[m][v] > mesh->weights[m - 1][v] ||
                                 (mesh->weights[m][v] == mesh->weights[m - 1][v] &&
                                  mesh->joints[m][v] < mesh->joints[m - 1][v]));
         --m) {
      std::swap(mesh->weights[m][v], mesh->weights[m - 1][v]);
      std::swap(mesh->joints[m][v], mesh->joints[m - 1][v]);
    }
}

AnimationChannel rotation_channel(uint32_t node, const std::vector<float>& times, const std::vector<Quat>& keys) {
  AnimationChannel c;
  c.node = node;
  c.path = ChannelPath::kRotation;
  c.interpolation = Interpolation::kLinear;
  c.times = times;
  Quat previous;
  for (size_t k = 0; k < keys.size(); ++k) {
    Quat q = keys[k];
    // Keep consecutive keys in the same hemisphere (slerp would flip them anyway).
    if (k > 0 && glm::dot(q, previous) < 0) q = -q;
    previous = q;
    c.values.push_back(float(q.x));
    c.values.push_back(float(q.y));
    c.values.push_back(float(q.z));
    c.values.push_back(float(q.w));
  }
  return c;
}

AnimationChannel translation_channel(uint32_t node, const std::vector<float>& times, const std::vector<V3>& keys) {
  AnimationChannel c;
  c.node = node;
  c.path = ChannelPath::kTranslation;
  c.interpolation = Interpolation::kLinear;
  c.times = times;
  for (const V3& t : keys) {
    c.values.push_back(float(t.x));
    c.values.push_back(float(t.y));
    c.values.push_back(float(t.z));
  }
  return c;
}

void add_attributes(SkinnedMesh* mesh, std::vector<float> normals, std::vector<float> uvs) {
  VertexAttribute normal;
  normal.name = "NORMAL";
  normal.kind = AttributeKind::kNormal;
  normal.component_count = 3;
  normal.values = std::move(normals);
  VertexAttribute texcoord;
  texcoord.name = "TEXCOORD_0";
  texcoord.kind = AttributeKind::kGeneric;
  texcoord.component_count = 2;
  texcoord.values = std::move(uvs);
  mesh->attributes.push_back(std::move(normal));
  mesh->attributes.push_back(std::move(texcoord));
}

}  // namespace procedural
}  // namespace poselod
