// SPDX-License-Identifier: MIT
// The simplified mesh as the engine leaves it: render vertices in model space with capped,
// normalized influences, in the input's vertex order.
#include "internal/collapse_engine.h"

#include <algorithm>

namespace poselod {
namespace internal {

void CollapseEngine::output_vertex(uint32_t v, float* floats, uint16_t* joints, float* weights) const {
  const SkinnedMesh& in = *setup_.mesh;
  const uint32_t p = setup_.welded->point_of_vertex[v];
  if (moved_[p]) {
    floats[0] = float(x_[p] * setup_.scale + setup_.center[0]);
    floats[1] = float(y_[p] * setup_.scale + setup_.center[1]);
    floats[2] = float(z_[p] * setup_.scale + setup_.center[2]);
  } else {
    floats[0] = in.x[v];
    floats[1] = in.y[v];
    floats[2] = in.z[v];
  }
  uint32_t offset = 3;
  for (const VertexAttribute& a : attributes_) {
    std::copy_n(&a.values[size_t(v) * a.component_count], a.component_count, floats + offset);
    offset += a.component_count;
  }
  if (in.influence_count == 0) return;
  const uint32_t cap = std::min<uint32_t>(setup_.options.influence_cap, slot_count_);
  InfluenceSet set;
  if (moved_[p]) {
    set = influences_[p];
  } else {
    set.count = in.influence_count;
    for (uint32_t s = 0; s < in.influence_count; ++s) {
      set.joint[s] = in.joints[s][v];
      set.weight[s] = in.weights[s][v];
    }
  }
  uint32_t nonzero = 0;
  for (uint32_t s = 0; s < set.count; ++s) nonzero += set.weight[s] > 0;
  if (nonzero > cap || moved_[p]) set = normalize_influences(set, cap);
  for (uint32_t s = 0; s < in.influence_count; ++s) {
    joints[s] = s < set.count && set.weight[s] > 0 ? set.joint[s] : 0;
    weights[s] = s < set.count ? set.weight[s] : 0.0f;
  }
}

void CollapseEngine::write_mesh(SkinnedMesh* out) const {
  const SkinnedMesh& in = *setup_.mesh;
  const WeldedMesh& w = *setup_.welded;
  std::vector<uint32_t> remap(in.vertex_count(), ~0u);
  std::vector<uint32_t> order;
  for (size_t t = 0; t < tri_alive_.size(); ++t) {
    if (!tri_alive_[t]) continue;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = tri_wedges_[t * 3 + k];
      if (remap[v] == ~0u) {
        remap[v] = 0;
        order.push_back(v);
      }
    }
  }
  std::sort(order.begin(), order.end());  // keep the input's vertex order
  for (size_t i = 0; i < order.size(); ++i) remap[order[i]] = uint32_t(i);
  const size_t nv = order.size();
  const uint32_t stride = float_stride_, slots = in.influence_count;

  SkinnedMesh m;
  m.x.resize(nv);
  m.y.resize(nv);
  m.z.resize(nv);
  m.influence_count = in.influence_count;
  m.joint_count = in.joint_count;
  for (uint32_t s = 0; s < slots; ++s) {
    m.joints[s].assign(nv, 0);
    m.weights[s].assign(nv, 0.0f);
  }
  m.attributes.resize(attributes_.size());
  for (size_t a = 0; a < attributes_.size(); ++a) {
    m.attributes[a].name = attributes_[a].name;
    m.attributes[a].kind = attributes_[a].kind;
    m.attributes[a].component_count = attributes_[a].component_count;
    m.attributes[a].values.resize(nv * attributes_[a].component_count);
  }
  std::vector<float> floats(stride);
  uint16_t joints[kMaxInfluences];
  float weights[kMaxInfluences];
  for (size_t i = 0; i < nv; ++i) {
    output_vertex(order[i], floats.data(), joints, weights);
    m.x[i] = floats[0];
    m.y[i] = floats[1];
    m.z[i] = floats[2];
    uint32_t offset = 3;
    for (VertexAttribute& a : m.attributes) {
      std::copy_n(floats.begin() + offset, a.component_count, a.values.begin() + long(i * a.component_count));
      offset += a.component_count;
    }
    for (uint32_t s = 0; s < slots; ++s) {
      m.joints[s][i] = joints[s];
      m.weights[s][i] = weights[s];
    }
  }
  for (size_t t = 0; t < tri_alive_.size(); ++t) {
    if (!tri_alive_[t]) continue;
    for (int k = 0; k < 3; ++k) m.indices.push_back(remap[tri_wedges_[t * 3 + k]]);
    m.materials.push_back(in.materials[w.triangle_source[t]]);
  }
  *out = std::move(m);
}

}  // namespace internal
}  // namespace poselod
