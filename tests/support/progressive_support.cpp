// SPDX-License-Identifier: MIT
#include "progressive_support.h"

#include <catch2/catch.hpp>


namespace poselod {
namespace test {

SkinningPoses table_poses(const ProceduralRig& rig, size_t count) {
  SkinningPoses poses;
  std::string error;
  bool humanoid = false;
  INFO(error);
  REQUIRE(sample_table_poses(rig, count, &poses, &error, &humanoid));
  REQUIRE(humanoid);
  return poses;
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
