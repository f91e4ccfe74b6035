// SPDX-License-Identifier: MIT
#pragma once

// ProgressiveMeshData: the owning form of a progressive mesh (playback/impl/progressive_mesh_storage.h)
// as the offline layer produces it, plus the vertex layout (which attribute each run of floats is) so
// that levels can be turned back into SkinnedMesh for export.

#include <cstdint>
#include <string>
#include <vector>

#include "poselod/offline/collapse_log.h"
#include "poselod/offline/skinned_mesh.h"
#include "poselod/playback/impl/progressive_mesh_storage.h"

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

// The meshes at several split counts, in the order given, through one playback (each level is
// reached incrementally from the previous one, so ascending counts cost one pass over the splits).
// `geometry_only`: positions, influences and triangles only (no other attributes, no materials).
std::vector<SkinnedMesh> level_meshes(const ProgressiveMeshData& data, const std::vector<uint32_t>& split_counts,
                                      bool geometry_only);

}  // namespace poselod
