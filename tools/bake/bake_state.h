// SPDX-License-Identifier: MIT
#pragma once

// What a bake holds between its steps (bake_command.cpp): the input once read, and every mesh's
// results until the outputs are written. Internal to the bake command.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "gltf/gltf_import.h"
#include "measure/level_errors.h"
#include "poselod/offline/progressive_mesh_data.h"
#include "poselod/offline/simplify_job.h"
#include "poses/pose_config.h"
#include "poses/pose_setup.h"
#include "join_pieces.h"
#include "shared_borders.h"

namespace poselod {

struct LodReport {
  double ratio = 0;
  uint32_t splits = 0, triangles = 0;
  float error = 0;
  bool duplicate = false;  // the same mesh as the finer level: not written
  bool removed = false;    // a small closed piece this level leaves out (small_pieces.h)
};

// One piece of a joined mesh (join_pieces.h).
struct PieceReport {
  std::string name;
  size_t triangles_before = 0, triangles_after = 0;
};

struct MeshReport {
  std::string name;
  bool skinned = false;
  SimplifyStats stats;
  size_t target = 0;           // per-mesh budget: this mesh's own target
  std::vector<LodReport> lods;
  double radius = 0;
  // Character budget (character_budget.h): the level taken from the collapse sequence.
  uint32_t splits = 0;         // splits kept over the mesh's base
  double error = 0;            // that level's error, world units
  double error_scale = 1;      // world units per model unit
  std::string stop;            // why the mesh is at that level (character_budget.cpp)
  size_t base_triangles = 0;   // its simplest level
  size_t shared_border = 0;    // its vertices on borders shared with other meshes (locked)
  std::vector<PieceReport> pieces;  // the file's meshes joined into this one (join_pieces.h)
  double removal_error = HUGE_VAL;  // leaving it out costs this much (small_pieces.h); infinity: never
  bool removed = false;             // left out of the simplified glTF by the character's budget
};

// What the bake knows once its input is read: the glTF, its scene and the pose distribution.
struct BakeInput {
  tinygltf::Model model;
  ImportedScene scene;
  PoseConfig config;
  PoseSetup poses;
  bool any_skinned = false;
  uint64_t loaded_bytes = 0;   // the file's buffers and images
  uint64_t memory_limit = 0;   // --max-memory, or the default
  uint64_t estimated_bytes = 0;
  bool character = false;      // one budget over the file's meshes (character_budget.h)
  JoinedPieces joins;          // with it, the pieces joined for the bake (scene.meshes are the joined meshes)
  SharedBorders borders;       // where the bake's meshes meet: locked for the bake
  // The error ceiling (choose_ceiling, character_budget.h): world units, or with --per-mesh and
  // --max-error each mesh's model units; infinity when lifted (--max-error inf) or not set.
  double ceiling = HUGE_VAL;
  bool ceiling_model_units = false;
  double diagonal = 0;         // the character's bounding-box diagonal as drawn (SharedBorders::diagonal), world units
  std::string ceiling_source;  // how it was set, for messages ("--max-error", ...)
  std::vector<std::string> warnings;
  std::vector<size_t> level_samples;  // per mesh, the area samples of its level errors (level_samples.h)
  std::vector<SkinningPoses> skin_poses;  // per skin, the sampled poses as skinning matrices (none if nothing is skinned)
};

// Every mesh's results, kept until the outputs are written.
struct BakeResults {
  std::vector<SkinnedMesh> simplified;
  std::vector<ProgressiveMeshData> chains;           // with --stream, --lods or the character budget
  std::vector<std::vector<SkinnedMesh>> lod_meshes;  // the --lods levels
  std::vector<std::vector<LevelError>> tables;       // measured level errors
  std::vector<std::vector<double>> coverages;        // MSFT_screencoverage
  std::vector<std::vector<double>> lod_errors;       // poselod_lod_errors
  std::vector<MeshReport> reports;
  bool character = false;              // one budget over all meshes (character_budget.h)
  size_t target = 0;                   // the character's triangle target
  bool reached_target = true;
  double seconds_budget = 0;           // choosing the levels and extracting them
  double seconds_weld = 0, seconds_quadrics = 0, seconds_collapse = 0, seconds_progressive = 0, seconds_levels = 0;
  size_t stream_bytes = 0;
  double seconds_encode = 0;
};

}  // namespace poselod
