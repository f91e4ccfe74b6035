// SPDX-License-Identifier: MIT
#pragma once

// ProgressiveMeshData: the owning form of a progressive mesh (playback/progressive_mesh.h) as
// the build layer produces it, plus the vertex layout (which attribute each run of floats is) so
// that levels can be turned back into SkinnedMesh for export.

#include <cstdint>
#include <string>
#include <vector>

#include "poselod/build/collapse_log.h"
#include "poselod/build/skinned_mesh.h"
#include "poselod/playback/progressive_mesh.h"

namespace poselod {

struct ProgressiveMeshData {
  uint32_t vertex_count = 0, base_vertex_count = 0, material_count = 0, split_count = 0;
  uint32_t float_stride = 3, influence_count = 0;
  std::vector<VertexAttribute> layout;  // names, kinds and component counts; values empty
  uint32_t joint_count = 0;             // joints in the skin (influences index it)

  std::vector<uint32_t> material_offsets, base_triangle_counts, base_indices;
  std::vector<float> vertex_floats;
  std::vector<uint16_t> vertex_joints;
  std::vector<float> vertex_weights;
  std::vector<uint32_t> split_vertex_offsets, vertex_parent;
  std::vector<uint32_t> split_triangle_offsets, added_triangle_slots, added_triangle_indices;
  std::vector<uint32_t> split_corner_offsets, corner_index, corner_coarse, corner_fine;
  std::vector<uint32_t> split_update_offsets, update_vertex;
  std::vector<float> update_coarse_floats, update_fine_floats;
  std::vector<uint16_t> update_coarse_joints, update_fine_joints;
  std::vector<float> update_coarse_weights, update_fine_weights;
  std::vector<float> split_error;

  ProgressiveMeshView view() const;
};

// Orders the log's vertices and triangles into prefixes (see progressive_mesh.h) and reverses the
// collapses into splits. `layout` and `joint_count` describe the vertex data.
ProgressiveMeshData build_progressive_mesh(const CollapseLog& log, const std::vector<VertexAttribute>& layout,
                                           uint32_t joint_count);

// The mesh at `split_count` splits as a SkinnedMesh (vertices the level uses, in vertex order;
// material ids = the progressive mesh's materials).
SkinnedMesh level_mesh(const ProgressiveMeshData& data, uint32_t split_count);

}  // namespace poselod
