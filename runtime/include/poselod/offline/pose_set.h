// SPDX-License-Identifier: MIT
#pragma once

// PoseSet: sampled skeleton poses as node globals, with Monte Carlo weights (sum 1) and a label
// per pose ("bind", "model 3", "clip Walk @ 0.533 s"). skinning_poses() turns it into the
// per-joint skinning matrices of one skin: K_j = G_j * IBM_j.

#include <cstddef>
#include <string>
#include <vector>

#include "poselod/base/affine.h"
#include "poselod/offline/skeleton.h"
#include "poselod/offline/skinning_poses.h"

namespace poselod {

struct PoseSet {
  size_t pose_count = 0;
  size_t node_count = 0;
  std::vector<Affine3> globals;  // [pose][node]
  std::vector<double> weights;   // pose_count, sum 1
  std::vector<std::string> labels;

  const Affine3& global(size_t pose, size_t node) const { return globals[pose * node_count + node]; }
};

SkinningPoses skinning_poses(const Skeleton& skeleton, size_t skin_index, const PoseSet& poses);

}  // namespace poselod
