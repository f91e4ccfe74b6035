// SPDX-License-Identifier: MIT
#pragma once

// ProgressiveMeshData: the owning form of a progressive mesh (playback/progressive_mesh_storage.h)
// as the build layer produces it, plus the vertex layout (which attribute each run of floats is) so
// that levels can be turned back into SkinnedMesh for export.

#include <cstdint>
#include <string>
#include <vector>

#include "poselod/build/collapse_log.h"
#include "poselod/build/skinned_mesh.h"
#include "poselod/playback/progressive_mesh_storage.h"

namespace poselod {

struct ProgressiveMeshData : ProgressiveMeshStorage {
  std::vector<VertexAttribute> layout;  // names, kinds and component counts; values empty
};

// Orders the log's vertices and triangles into prefixes (see progressive_mesh.h) and reverses the
// collapses into splits. `layout` and `joint_count` describe the vertex data.
ProgressiveMeshData build_progressive_mesh(const CollapseLog& log, const std::vector<VertexAttribute>& layout,
                                           uint32_t joint_count);

// The mesh at `split_count` splits as a SkinnedMesh (vertices the level uses, in vertex order;
// material ids = the progressive mesh's materials).
SkinnedMesh level_mesh(const ProgressiveMeshData& data, uint32_t split_count);

}  // namespace poselod
