// SPDX-License-Identifier: MIT
#include "poselod/offline/pose_set.h"

namespace poselod {

SkinningPoses skinning_poses(const Skeleton& skeleton, size_t skin_index, const PoseSet& poses) {
  const Skin& skin = skeleton.skins[skin_index];
  SkinningPoses out;
  out.pose_count = poses.pose_count;
  out.joint_count = skin.joints.size();
  out.matrices.resize(out.pose_count * out.joint_count * 12);
  out.weights = poses.weights;
  for (size_t p = 0; p < poses.pose_count; ++p)
    for (size_t j = 0; j < skin.joints.size(); ++j)
      out.set_matrix(p, j, poses.global(p, skin.joints[j]) * skin.inverse_bind[j]);
  return out;
}

}  // namespace poselod
