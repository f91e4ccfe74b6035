// SPDX-License-Identifier: MIT
#pragma once

// Pose-independent quadrics (DeCoro & Rusinkiewicz 2005, eq. 10-13):
//
//     Qhat_v = sum_i rho_i * M_v(P_i)^T Q_v(P_i) M_v(P_i)          (sum_i rho_i = 1)
//
// For every pose P_i the points are skinned (M_v = sum_j w_vj K_j), each triangle's plane is
// taken in the deformed pose and weighted by its deformed area, open border edges add QSlim's
// perpendicular constraint planes (weighted by `border_weight` * squared deformed edge length),
// folded interior edges add fold planes (see `fold_weight`),
// and the resulting per-point quadric is pulled back to the reference pose through M_v.
// With `separate_poses` (the DSD baseline) the pull-back is skipped and one set of pose-space
// quadrics is written per pose instead of the weighted sum.
//
// Work: per pose, point blocks skin, triangle blocks build face quadrics, point blocks gather
// their faces through the CSR point->triangle lists (no scatter, no atomics) and accumulate.
// Blocks are fixed (internal/parallel.h), poses are summed in order: the result is bit-identical
// for any thread count. Does not own any buffer; run() only reads its inputs and writes `out`.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "poselod/base/span.h"
#include "poselod/base/status.h"
#include "poselod/offline/quadric.h"
#include "poselod/offline/skinned_mesh.h"
#include "poselod/offline/skinning_poses.h"
#include "poselod/offline/welded_mesh.h"

namespace poselod {

struct QuadricAccumulateJob {
  // Fails with kInvalidArgument if:
  //  - a position or influence stream is shorter than padded_count(point_count);
  //  - influence_count is not 0, 4 or 8 (0: rigid, every M_v is the identity);
  //  - triangles.size() is not a multiple of 3, or a triangle or border edge refers to a point
  //    >= point_count, or the CSR offsets are not point_count + 1 long and non-decreasing;
  //  - poses is null or fails SkinningPoses::validate(), or a used joint is >= poses->joint_count;
  //  - `out` is null or (with separate_poses) does not hold pose_count entries.
  Status validate() const;
  Status run() const;  // validate() first; nothing is written on failure

  // A job over a welded mesh: positions, influences and topology set from `mesh` (which must
  // outlive the job); poses and out still to be set.
  static QuadricAccumulateJob from_welded(const WeldedMesh& mesh);

  size_t point_count = 0;
  span<const float> x, y, z;  // padded, reference pose
  uint32_t influence_count = 0;
  span<const uint16_t> joints[kMaxInfluences];
  span<const float> weights[kMaxInfluences];

  span<const uint32_t> triangles;              // 3 point indices per triangle
  span<const uint32_t> point_triangle_offsets; // CSR, point_count + 1
  span<const uint32_t> point_triangles;
  span<const uint32_t> border_edges;           // 2 per edge, oriented as in its triangle
  span<const uint32_t> border_edge_triangle;   // 1 per edge
  span<const uint32_t> point_border_offsets;   // CSR, point_count + 1
  span<const uint32_t> point_borders;
  float border_weight = 1.0f;
  // Fold edges carry a plane through the edge with normal e x (n1 - n2) (n1, n2 the two face
  // normals), weighted by fold_weight * sin^2(theta / 2) * |e|^2 (theta the angle between the
  // normals): nothing on flat surface, like a border plane at a complete fold, so thin sheets and
  // shells keep their rims. 0 disables them.
  span<const uint32_t> fold_edges;           // 2 per edge
  span<const uint32_t> fold_edge_triangles;  // 2 per edge
  span<const uint32_t> point_fold_offsets;   // CSR, point_count + 1
  span<const uint32_t> point_folds;
  float fold_weight = 0.0f;

  const SkinningPoses* poses = nullptr;
  bool separate_poses = false;
  std::vector<QuadricStreams>* out = nullptr;  // resized by run(): 1 entry, or pose_count entries
};

}  // namespace poselod
