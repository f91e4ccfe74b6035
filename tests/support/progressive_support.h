// SPDX-License-Identifier: MIT
#pragma once

// Helpers for the progressive-mesh and stream tests: humanoid pose samples for a procedural rig,
// and a bake that keeps the whole collapse sequence.

#include <cstddef>

#include "poselod/offline/progressive_mesh_data.h"
#include "poselod/offline/simplify_job.h"
#include "poselod/offline/skinning_poses.h"
#include "procedural/procedural_rig.h"

namespace poselod {
namespace test {

// Skinning matrices of skin 0 for `count` poses sampled (default sampler and seed) from the
// humanoid pose table; fails the test if the rig is not recognized as a humanoid.
SkinningPoses table_poses(const ProceduralRig& rig, size_t count);

struct Baked {
  SkinnedMesh level;          // the level `target` selects
  ProgressiveMeshData data;   // the whole sequence (empty unless progressive)
  SimplifyStats stats;
};

Baked bake(const SkinnedMesh& mesh, const SkinningPoses& poses, Method method, Placement placement, size_t target,
           bool progressive = true);

}  // namespace test
}  // namespace poselod
