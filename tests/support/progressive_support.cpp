// SPDX-License-Identifier: MIT
#include "progressive_support.h"

#include <catch2/catch.hpp>

#include "poselod/build/pose_sampler.h"
#include "poselod/build/rig_tables.h"

namespace poselod {
namespace test {

SkinningPoses table_poses(const ProceduralRig& rig, size_t count) {
  bool humanoid = false;
  const PoseModel model = humanoid_pose_model(rig.skeleton, &humanoid);
  REQUIRE(humanoid);
  PoseSet set;
  PoseSamplerJob job;
  job.skeleton = &rig.skeleton;
  job.model = &model;
  job.model_pose_count = count;
  job.out = &set;
  REQUIRE(job.run() == Status::kOk);
  return skinning_poses(rig.skeleton, 0, set);
}

Baked bake(const SkinnedMesh& mesh, const SkinningPoses& poses, Method method, Placement placement, size_t target,
           bool progressive) {
  Baked b;
  SimplifyJob job;
  job.mesh = &mesh;
  job.poses = &poses;
  job.options.method = method;
  job.options.placement = placement;
  job.options.target_triangle_count = target;
  job.out_mesh = &b.level;
  job.out_stats = &b.stats;
  if (progressive) job.out_progressive = &b.data;
  std::string message;
  INFO(message);
  REQUIRE(job.run(&message) == Status::kOk);
  return b;
}

}  // namespace test
}  // namespace poselod
