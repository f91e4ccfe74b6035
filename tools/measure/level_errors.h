// SPDX-License-Identifier: MIT
#pragma once

// The per-level pose-aware error table of a progressive mesh, measured (not estimated from the
// quadrics): at a few dozen levels spread log-uniformly in triangle count between the base and
// the full mesh (plus any levels the caller asks for), the two-sided Hausdorff distance between
// that level and the full mesh, each skinned into each of a subset of the bake's sampled poses,
// taking the worst pose. Then made monotone: a coarser level never reports less error than a
// finer one (a running max from the full mesh down).
//
// Each side of a distance uses `samples` area samples plus its vertices (all of them up to
// `vertex_samples`, else an evenly strided subset of that many), measured to the exact closest point of
// the other side (Embree point queries). Distances are in the mesh's model units (the bind-pose
// space its positions are given in). Deterministic for any thread count.

#include <cstdint>
#include <string>
#include <vector>

#include "poselod/offline/progressive_mesh_data.h"
#include "poselod/offline/skinning_poses.h"
#include "poselod/playback/lod_select.h"

namespace poselod {

struct LevelErrorOptions {
  uint32_t levels = 24;      // log-uniform levels measured between base and full
  uint32_t poses = 8;        // of the given poses: this many, evenly spaced (all if fewer)
  size_t samples = 3000;     // area samples per surface, level and pose
  size_t vertex_samples = 0; // vertices probed per surface (all up to this many); 0: `samples`
  uint64_t seed = 1;
  std::vector<uint32_t> extra_splits;  // levels (split counts) to measure as well
};

// `poses`: the bake's skinning poses for this mesh's skin, or null for a static mesh (measured in
// the bind pose). Returns the table from the base (splits 0) to the full mesh (error 0), splits
// increasing, error non-increasing. Fails (message in `error`) if the mesh is empty or a level
// cannot be indexed.
bool measure_level_errors(const ProgressiveMeshData& data, const SkinningPoses* poses, const LevelErrorOptions& options,
                          std::vector<LevelError>* out, std::string* error);

// `m`'s positions skinned into pose `pose` of `poses` by linear blend skinning (model units in,
// the skin's units out; as they are when `poses` is null or the mesh has no influences), xyz
// floats; vertex blocks in parallel, the same result for any schedule.
std::vector<float> skin_positions(const SkinnedMesh& m, const SkinningPoses* poses, size_t pose);

// The split counts log-uniform in triangle count that measure_level_errors uses (0 and
// split_count included, ascending, unique).
std::vector<uint32_t> log_uniform_levels(const ProgressiveMeshData& data, uint32_t count);

}  // namespace poselod
