// SPDX-License-Identifier: MIT
#include "poselod/offline/skinning_poses.h"

#include <cmath>

namespace poselod {

void SkinningPoses::set_matrix(size_t pose, size_t joint, const Affine3& k) {
  float* out = matrix(pose, joint);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) out[r * 4 + c] = float(k.m[r][c]);
}

void SkinningPoses::blend(size_t pose, const uint16_t* joints, const float* w, uint32_t count, double out[12]) const {
  for (int e = 0; e < 12; ++e) out[e] = 0;
  for (uint32_t i = 0; i < count; ++i) {
    const float* k = matrix(pose, joints[i]);
    for (int e = 0; e < 12; ++e) out[e] += double(w[i]) * k[e];
  }
}

SkinningPoses SkinningPoses::make_bind_pose(size_t joint_count) {
  SkinningPoses poses;
  poses.pose_count = 1;
  poses.joint_count = joint_count > 0 ? joint_count : 1;
  poses.matrices.resize(poses.joint_count * 12);
  for (size_t j = 0; j < poses.joint_count; ++j) poses.set_matrix(0, j, Affine3::identity());
  poses.weights = {1.0};
  return poses;
}

SkinningPoses SkinningPoses::select(const std::vector<size_t>& indices) const {
  SkinningPoses out;
  out.pose_count = indices.size();
  out.joint_count = joint_count;
  out.matrices.reserve(indices.size() * joint_count * 12);
  double total = 0;
  for (size_t i : indices) {
    out.matrices.insert(out.matrices.end(), matrix(i, 0), matrix(i, 0) + joint_count * 12);
    out.weights.push_back(weights[i]);
    total += weights[i];
  }
  for (double& w : out.weights) w = total > 0 ? w / total : 1.0 / double(indices.size());
  return out;
}

Status SkinningPoses::validate() const {
  if (pose_count == 0 || joint_count == 0) return Status::kInvalidArgument;
  if (matrices.size() != pose_count * joint_count * 12 || weights.size() != pose_count)
    return Status::kInvalidArgument;
  for (float m : matrices)
    if (!std::isfinite(m)) return Status::kInvalidArgument;
  double total = 0;
  for (double w : weights) {
    if (!(w > 0) || !std::isfinite(w)) return Status::kInvalidArgument;
    total += w;
  }
  if (std::fabs(total - 1.0) > 1e-6) return Status::kInvalidArgument;
  return Status::kOk;
}

}  // namespace poselod
