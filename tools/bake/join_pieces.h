// SPDX-License-Identifier: MIT
#pragma once

// Pieces of one character that meet at shared open borders (a head meshed apart from its neck,
// shared_borders.h) are joined into one mesh for the bake, so that both sides of a border
// collapse together instead of being locked: the border's vertices weld into one point with a
// wedge per piece, which slides along the seam as material boundaries do (the pieces' primitives
// become the joined mesh's material slots), and the pieces meet without a crack at every level
// because they share the points. The glTF outputs split the joined meshes back (every mesh of
// the file keeps its node, skin and primitives); the stream carries a joined mesh as one mesh.
// Only the character budget joins (--per-mesh locks shared borders as before).
// Internal to the bake command.

#include <cstdint>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "gltf/gltf_import.h"
#include "shared_borders.h"

namespace poselod {

struct BakeResults;  // bake_state.h

struct JoinedPieces {
  // The file's meshes as imported but without their geometry (the bake's meshes hold it), and
  // which nodes are in the scene: what the glTF export reads (no skeleton or clips). Empty when
  // nothing was joined.
  ImportedScene file;
  std::vector<size_t> file_triangles;             // per file mesh: its triangles
  std::vector<std::vector<uint32_t>> members;     // per bake mesh: its meshes of `file`, in file order
  std::vector<std::vector<uint32_t>> first_slot;  // per bake mesh: each member's first material id
  bool joined() const { return !file.meshes.empty(); }
};

// Joins, transitively, every pair of meshes that share a border (borders->pairs) when both are
// skinned by the same skin (or both static on the same node: the same space) and have the same
// vertex layout (attributes, influence and joint counts). A joined mesh takes its first piece's
// place in scene->meshes; its slots are its pieces' slots in order. `borders` becomes the bake
// meshes': a joined mesh locks the shared-border vertices that did not weld with their partner
// (a position or skin that differs within the tolerance, a T-junction) and the vertices of each
// piece's largest triangle (so that no piece vanishes inside its joined mesh). False, with
// everything unchanged and `out` empty, when no pair joins.
bool join_pieces(ImportedScene* scene, SharedBorders* borders, JoinedPieces* out);

// The bake mesh k's display name: its glTF mesh's name, or its pieces' names joined by " + "
// (past 240 bytes the rest as " + N more").
std::string bake_mesh_name(const tinygltf::Model& model, const ImportedScene& scene, const JoinedPieces& joins,
                           size_t k);

// Bake mesh k (material ids = joined slots) cut into its pieces: one mesh per member with that
// member's slot ids and only the vertices its triangles use, in vertex order.
std::vector<SkinnedMesh> split_joined(const SkinnedMesh& joined, const JoinedPieces& joins, size_t k);

// The glTF export's per-file-mesh inputs from the bake meshes' results.
struct PieceOutputs {
  std::vector<SkinnedMesh> simplified;
  std::vector<std::vector<SkinnedMesh>> lod_meshes;
  std::vector<std::vector<double>> coverages, lod_errors;
  std::vector<uint8_t> removed;  // per file mesh: left out (small_pieces.h)
};

// Each piece of a joined mesh gets its cut of the simplified mesh and of every --lods level, and
// the joined mesh's coverages and level errors (so that all its pieces switch together); other
// meshes are moved over as they are. Consumes r->simplified and r->lod_meshes; fills each joined
// mesh's report with its pieces (name, triangles before and written: the simplified mesh's, or
// with --lods its last written level's).
PieceOutputs split_results(const tinygltf::Model& model, const JoinedPieces& joins, BakeResults* r);

}  // namespace poselod
