// SPDX-License-Identifier: MIT
#pragma once

// CollapseLog: everything a simplification did, in the simplifier's own numbering (wedges =
// canonical render vertices of the input SkinnedMesh, triangles = WeldedMesh triangles), fine to
// coarse, plus the final (base) state. build_progressive_mesh() turns it into a progressive mesh.
//
// Vertex data is recorded as it would be written out: `float_stride` floats (position xyz in
// model units, then every attribute of the mesh in order) and `influence_count` slots.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace poselod {

struct CollapseLog {
  uint32_t float_stride = 3;
  uint32_t influence_count = 0;
  uint32_t material_count = 1;
  std::vector<uint32_t> triangle_material;  // per simplifier triangle

  // Per collapse k (CSR offsets have collapse_count + 1 entries).
  std::vector<float> error;  // model units
  std::vector<uint32_t> removed_offsets, removed_wedge, removed_parent;  // wedge -> the wedge it merged into
  std::vector<float> removed_floats;     // data just before the collapse
  std::vector<uint16_t> removed_joints;
  std::vector<float> removed_weights;
  std::vector<uint32_t> killed_offsets, killed_triangle, killed_corners;  // 3 wedges per killed triangle
  std::vector<uint32_t> corner_offsets, corner_triangle, corner_from, corner_to;
  std::vector<uint8_t> corner_k;
  std::vector<uint32_t> update_offsets, update_wedge;
  std::vector<float> update_fine_floats, update_coarse_floats;  // before / after the collapse
  std::vector<uint16_t> update_fine_joints, update_coarse_joints;
  std::vector<float> update_fine_weights, update_coarse_weights;

  // The state after the last collapse.
  std::vector<uint32_t> base_triangle, base_corners;  // alive triangles and their 3 wedges
  std::vector<uint32_t> base_wedge;                   // wedges the base uses, ascending
  std::vector<float> base_floats;                     // per base wedge
  std::vector<uint16_t> base_joints;
  std::vector<float> base_weights;

  size_t collapse_count() const { return error.size(); }
};

}  // namespace poselod
