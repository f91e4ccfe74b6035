// SPDX-License-Identifier: MIT
#include "poselod/offline/progressive_mesh_data.h"

#include <algorithm>
#include <unordered_map>

#include "poselod/base/assert.h"

namespace poselod {

namespace {

// Appends record `i` of `src` (records of `n` values each) to `dst`.
template <class T>
void append(std::vector<T>* dst, const std::vector<T>& src, size_t i, size_t n) {
  dst->insert(dst->end(), src.data() + i * n, src.data() + (i + 1) * n);
}

}  // namespace

ProgressiveMeshData build_progressive_mesh(const CollapseLog& log, const std::vector<VertexAttribute>& layout,
                                           uint32_t joint_count) {
  ProgressiveMeshData d;
  const uint32_t stride = log.float_stride, slots = log.influence_count;
  const size_t collapses = log.collapse_count();
  d.float_stride = stride;
  d.influence_count = slots;
  d.material_count = std::max<uint32_t>(log.material_count, 1);
  d.joint_count = joint_count;
  for (const VertexAttribute& a : layout) {
    VertexAttribute l = a;
    l.values.clear();
    d.layout.push_back(std::move(l));
  }

  // Vertex order: base wedges, then the wedges each split adds (collapses in reverse).
  std::unordered_map<uint32_t, uint32_t> vertex_of;
  vertex_of.reserve(log.base_wedge.size() + log.removed_wedge.size());
  for (uint32_t w : log.base_wedge) vertex_of.emplace(w, uint32_t(vertex_of.size()));
  d.base_vertex_count = uint32_t(vertex_of.size());
  for (size_t k = collapses; k-- > 0;)
    for (uint32_t i = log.removed_offsets[k]; i < log.removed_offsets[k + 1]; ++i)
      vertex_of.emplace(log.removed_wedge[i], uint32_t(vertex_of.size()));
  d.vertex_count = uint32_t(vertex_of.size());
  auto id = [&](uint32_t wedge) {
    auto it = vertex_of.find(wedge);
    POSELOD_ASSERT(it != vertex_of.end(), "collapse log refers to an unknown wedge");
    return it->second;
  };

  // Triangle slots: per material region, base triangles first, then each split's additions.
  const uint32_t m_count = d.material_count;
  std::vector<uint32_t> region(m_count, 0), base_count(m_count, 0);
  for (uint32_t t : log.base_triangle) ++base_count[log.triangle_material[t]];
  for (uint32_t t : log.killed_triangle) ++region[log.triangle_material[t]];
  d.material_offsets.assign(m_count + 1, 0);
  for (uint32_t m = 0; m < m_count; ++m) d.material_offsets[m + 1] = d.material_offsets[m] + base_count[m] + region[m];
  d.base_triangle_counts = base_count;
  std::unordered_map<uint32_t, uint32_t> slot_of;
  std::vector<uint32_t> fill(m_count);
  for (uint32_t m = 0; m < m_count; ++m) fill[m] = d.material_offsets[m];
  std::vector<std::vector<uint32_t>> base_by_material(m_count);
  for (size_t i = 0; i < log.base_triangle.size(); ++i) {
    const uint32_t t = log.base_triangle[i], m = log.triangle_material[t];
    slot_of.emplace(t, fill[m]++);
    for (int c = 0; c < 3; ++c) base_by_material[m].push_back(id(log.base_corners[i * 3 + size_t(c)]));
  }
  for (uint32_t m = 0; m < m_count; ++m) d.base_indices.insert(d.base_indices.end(), base_by_material[m].begin(),
                                                               base_by_material[m].end());
  for (size_t k = collapses; k-- > 0;)
    for (uint32_t i = log.killed_offsets[k]; i < log.killed_offsets[k + 1]; ++i) {
      const uint32_t t = log.killed_triangle[i];
      slot_of.emplace(t, fill[log.triangle_material[t]]++);
    }

  // Vertex data: base data, then each added vertex's data just before its removal.
  d.vertex_floats.resize(size_t(d.vertex_count) * stride);
  d.vertex_joints.resize(size_t(d.vertex_count) * slots);
  d.vertex_weights.resize(size_t(d.vertex_count) * slots);
  for (size_t i = 0; i < log.base_wedge.size(); ++i) {
    std::copy_n(log.base_floats.data() + i * stride, stride, d.vertex_floats.data() + i * stride);
    std::copy_n(log.base_joints.data() + i * slots, slots, d.vertex_joints.data() + i * slots);
    std::copy_n(log.base_weights.data() + i * slots, slots, d.vertex_weights.data() + i * slots);
  }

  // Splits: collapse k reversed is split s = collapses - 1 - k.
  d.split_count = uint32_t(collapses);
  d.split_vertex_offsets.push_back(0);
  d.split_triangle_offsets.push_back(0);
  d.split_corner_offsets.push_back(0);
  d.split_update_offsets.push_back(0);
  std::vector<float> running(collapses);
  float worst = 0;
  for (size_t k = 0; k < collapses; ++k) running[k] = worst = std::max(worst, log.error[k]);
  for (size_t s = 0; s < collapses; ++s) {
    const size_t k = collapses - 1 - s;
    for (uint32_t i = log.removed_offsets[k]; i < log.removed_offsets[k + 1]; ++i) {
      const uint32_t v = id(log.removed_wedge[i]);
      std::copy_n(log.removed_floats.data() + size_t(i) * stride, stride, d.vertex_floats.data() + size_t(v) * stride);
      std::copy_n(log.removed_joints.data() + size_t(i) * slots, slots, d.vertex_joints.data() + size_t(v) * slots);
      std::copy_n(log.removed_weights.data() + size_t(i) * slots, slots, d.vertex_weights.data() + size_t(v) * slots);
      d.vertex_parent.push_back(id(log.removed_parent[i]));
    }
    for (uint32_t i = log.killed_offsets[k]; i < log.killed_offsets[k + 1]; ++i) {
      d.added_triangle_slots.push_back(slot_of.at(log.killed_triangle[i]));
      for (int c = 0; c < 3; ++c) d.added_triangle_indices.push_back(id(log.killed_corners[size_t(i) * 3 + size_t(c)]));
    }
    for (uint32_t i = log.corner_offsets[k]; i < log.corner_offsets[k + 1]; ++i) {
      d.corner_index.push_back(slot_of.at(log.corner_triangle[i]) * 3 + log.corner_k[i]);
      d.corner_coarse.push_back(id(log.corner_to[i]));
      d.corner_fine.push_back(id(log.corner_from[i]));
    }
    for (uint32_t i = log.update_offsets[k]; i < log.update_offsets[k + 1]; ++i) {
      d.update_vertex.push_back(id(log.update_wedge[i]));
      append(&d.update_coarse_floats, log.update_coarse_floats, i, stride);
      append(&d.update_fine_floats, log.update_fine_floats, i, stride);
      append(&d.update_coarse_joints, log.update_coarse_joints, i, slots);
      append(&d.update_fine_joints, log.update_fine_joints, i, slots);
      append(&d.update_coarse_weights, log.update_coarse_weights, i, slots);
      append(&d.update_fine_weights, log.update_fine_weights, i, slots);
    }
    d.split_vertex_offsets.push_back(uint32_t(d.vertex_parent.size()));
    d.split_triangle_offsets.push_back(uint32_t(d.added_triangle_slots.size()));
    d.split_corner_offsets.push_back(uint32_t(d.corner_index.size()));
    d.split_update_offsets.push_back(uint32_t(d.update_vertex.size()));
    d.split_error.push_back(running[k]);
  }
  return d;
}

namespace {

// The current level of `playback` (over `buffers`) as a SkinnedMesh.
SkinnedMesh current_level(const ProgressiveMeshData& data, const ProgressivePlayback& playback, const PlaybackBuffers& b,
                          bool geometry_only) {
  SkinnedMesh m;
  const uint32_t nv = playback.vertex_count(), stride = data.float_stride, slots = data.influence_count;
  m.x.resize(nv);
  m.y.resize(nv);
  m.z.resize(nv);
  for (uint32_t v = 0; v < nv; ++v) {
    m.x[v] = b.floats[size_t(v) * stride];
    m.y[v] = b.floats[size_t(v) * stride + 1];
    m.z[v] = b.floats[size_t(v) * stride + 2];
  }
  if (!geometry_only) {
    uint32_t offset = 3;
    for (const VertexAttribute& l : data.layout) {
      VertexAttribute a = l;
      a.values.resize(size_t(nv) * a.component_count);
      for (uint32_t v = 0; v < nv; ++v)
        for (uint32_t c = 0; c < a.component_count; ++c)
          a.values[size_t(v) * a.component_count + c] = b.floats[size_t(v) * stride + offset + c];
      offset += a.component_count;
      m.attributes.push_back(std::move(a));
    }
  }
  m.influence_count = slots;
  m.joint_count = data.joint_count;
  for (uint32_t s = 0; s < slots; ++s) {
    m.joints[s].resize(nv);
    m.weights[s].resize(nv);
    for (uint32_t v = 0; v < nv; ++v) {
      m.joints[s][v] = b.joints[size_t(v) * slots + s];
      m.weights[s][v] = b.weights[size_t(v) * slots + s];
    }
  }
  for (uint32_t mat = 0; mat < data.material_count; ++mat) {
    const uint32_t first = data.material_offsets[mat], count = playback.material_triangle_count(mat);
    m.indices.insert(m.indices.end(), b.indices.begin() + long(first) * 3, b.indices.begin() + long(first + count) * 3);
    if (!geometry_only) m.materials.insert(m.materials.end(), count, mat);
  }
  return m;
}

}  // namespace

std::vector<SkinnedMesh> level_meshes(const ProgressiveMeshData& data, const std::vector<uint32_t>& split_counts,
                                      bool geometry_only) {
  const ProgressiveMeshView view = data.view();
  std::vector<uint32_t> indices(size_t(view.triangle_count()) * 3);
  std::vector<float> floats(size_t(data.vertex_count) * data.float_stride);
  std::vector<uint16_t> joints(size_t(data.vertex_count) * data.influence_count);
  std::vector<float> weights(size_t(data.vertex_count) * data.influence_count);
  PlaybackBuffers buffers{indices, floats, joints, weights};
  ProgressivePlayback playback;
  const Status status = playback.reset(view, buffers);
  POSELOD_ASSERT(status == Status::kOk, "progressive mesh data does not validate");
  (void)status;
  std::vector<SkinnedMesh> out;
  out.reserve(split_counts.size());
  for (uint32_t splits : split_counts) {
    playback.set_split_count(splits);
    out.push_back(current_level(data, playback, buffers, geometry_only));
  }
  return out;
}

SkinnedMesh level_mesh(const ProgressiveMeshData& data, uint32_t split_count) {
  return std::move(level_meshes(data, {split_count}, false)[0]);
}

}  // namespace poselod
