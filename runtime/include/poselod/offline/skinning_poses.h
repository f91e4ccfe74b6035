// SPDX-License-Identifier: MIT
#pragma once

// SkinningPoses: the skeleton poses a bake integrates over, reduced to what the per-vertex work
// needs: for every pose i and skin joint j the skinning matrix K_j(P_i) = G_j(P_i) * IBM_j, a 3x4
// row-major affine map from bind-pose model space to posed model space (floats), and the pose's
// Monte Carlo weight rho(P_i). Weights are positive and sum to 1.
//
// At the bind pose every K_j is the identity. A static mesh is simplified with one identity pose
// (make_bind_pose()).

#include <cstddef>
#include <vector>

#include "poselod/base/affine.h"
#include "poselod/base/status.h"

namespace poselod {

struct SkinningPoses {
  size_t pose_count = 0;
  size_t joint_count = 0;
  std::vector<float> matrices;  // pose_count * joint_count * 12, [pose][joint][row][col]
  std::vector<double> weights;  // pose_count, sum 1

  const float* matrix(size_t pose, size_t joint) const { return &matrices[(pose * joint_count + joint) * 12]; }
  float* matrix(size_t pose, size_t joint) { return &matrices[(pose * joint_count + joint) * 12]; }
  void set_matrix(size_t pose, size_t joint, const Affine3& k);

  // The blended skinning matrix sum_i weights[i] * K_{joints[i]}(pose) (3x4 row-major), summed
  // in double in the order given; `count` influences.
  void blend(size_t pose, const uint16_t* joints, const float* weights, uint32_t count, double out[12]) const;

  // One pose with identity matrices for `joint_count` joints (at least one), weight 1.
  static SkinningPoses make_bind_pose(size_t joint_count);

  // The subset of poses `indices` (in that order), weights renormalized to sum 1.
  SkinningPoses select(const std::vector<size_t>& indices) const;

  // Fails with kInvalidArgument if sizes disagree, a matrix entry is not finite, or a weight is
  // not positive and finite.
  Status validate() const;
};

}  // namespace poselod
