// SPDX-License-Identifier: MIT
#include "poselod/playback/impl/progressive_mesh_storage.h"

namespace poselod {
namespace {

template <class T>
span<const T> prefix(const std::vector<T>& v, size_t count) {
  return span<const T>(v.data(), count < v.size() ? count : v.size());
}

}  // namespace

ProgressiveMeshView ProgressiveMeshStorage::view(uint32_t splits) const {
  if (splits > split_count) splits = split_count;
  ProgressiveMeshView v;
  v.vertex_count = vertex_count;
  v.base_vertex_count = base_vertex_count;
  v.material_count = material_count;
  v.split_count = splits;
  v.float_stride = float_stride;
  v.influence_count = influence_count;
  v.joint_count = joint_count;
  v.material_offsets = material_offsets;
  v.base_triangle_counts = base_triangle_counts;
  v.base_indices = base_indices;
  v.vertex_floats = vertex_floats;
  v.vertex_joints = vertex_joints;
  v.vertex_weights = vertex_weights;
  const size_t offsets = size_t(splits) + 1;
  auto at = [&](const std::vector<uint32_t>& csr) -> size_t { return csr.size() > splits ? csr[splits] : 0; };
  const size_t nv = at(split_vertex_offsets), nt = at(split_triangle_offsets);
  const size_t nc = at(split_corner_offsets), nu = at(split_update_offsets);
  const size_t stride = float_stride, slots = influence_count;
  v.split_vertex_offsets = prefix(split_vertex_offsets, offsets);
  v.vertex_parent = prefix(vertex_parent, nv);
  v.split_triangle_offsets = prefix(split_triangle_offsets, offsets);
  v.added_triangle_slots = prefix(added_triangle_slots, nt);
  v.added_triangle_indices = prefix(added_triangle_indices, nt * 3);
  v.split_corner_offsets = prefix(split_corner_offsets, offsets);
  v.corner_index = prefix(corner_index, nc);
  v.corner_coarse = prefix(corner_coarse, nc);
  v.corner_fine = prefix(corner_fine, nc);
  v.split_update_offsets = prefix(split_update_offsets, offsets);
  v.update_vertex = prefix(update_vertex, nu);
  v.update_coarse_floats = prefix(update_coarse_floats, nu * stride);
  v.update_fine_floats = prefix(update_fine_floats, nu * stride);
  v.update_coarse_joints = prefix(update_coarse_joints, nu * slots);
  v.update_fine_joints = prefix(update_fine_joints, nu * slots);
  v.update_coarse_weights = prefix(update_coarse_weights, nu * slots);
  v.update_fine_weights = prefix(update_fine_weights, nu * slots);
  v.split_error = prefix(split_error, splits);
  return v;
}

}  // namespace poselod
