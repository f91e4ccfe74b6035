// SPDX-License-Identifier: MIT
#pragma once

// ProgressiveMeshStorage: owning arrays of a progressive mesh, one std::vector per field of
// ProgressiveMeshView (progressive_mesh.h has the meaning of each). The offline layer fills one
// from the collapse log (ProgressiveMeshData), the stream decoder one per mesh as chunks arrive.
// Allocation happens only where those producers size the arrays; views and playback do not
// allocate.

#include <cstdint>
#include <vector>

#include "poselod/playback/progressive_mesh.h"

namespace poselod {

struct ProgressiveMeshStorage {
  uint32_t vertex_count = 0, base_vertex_count = 0, material_count = 0, split_count = 0;
  uint32_t float_stride = 3, influence_count = 0;
  uint32_t joint_count = 0;  // joints in the skin (influences index it)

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

  // All splits.
  ProgressiveMeshView view() const { return view(split_count); }
  // The first `splits` splits (clamped to split_count; the CSR arrays must already hold their
  // offsets): what a stream decoder exposes while the rest is still arriving. Never reads past
  // an array: one shorter than the counts give (a default-constructed storage, say) is cut to
  // what it holds, and the view then fails validate().
  ProgressiveMeshView view(uint32_t splits) const;
};

}  // namespace poselod
