// SPDX-License-Identifier: MIT
#pragma once

// Where separately meshed pieces of a character meet: a head piece's open border lying on a neck
// piece's. Under the character's budget such pieces are joined for the bake (join_pieces.h) and
// their borders collapse together; borders that cannot join, and all of them with --per-mesh, are
// locked in both meshes (SimplifyJob::locked_vertices), so that the pieces stay joined, without a
// crack, at every level of every output. Internal to the bake command.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "gltf/gltf_import.h"

namespace poselod {

struct SharedBorders {
  std::vector<std::vector<uint8_t>> locked;  // per mesh, per vertex: 1 on a shared border
  std::vector<size_t> counts;                // per mesh: its vertices on a shared border
  std::vector<std::pair<uint32_t, uint32_t>> pairs;  // meshes (i < j) that share a border, in order
  double diagonal = 0;  // the scene's bounding-box diagonal as drawn (world units; 0 when empty)
};

// The vertices on an open border of their mesh (an edge of one triangle once the mesh is welded
// as the simplifier welds it) that lie where an open-border vertex of another mesh lies, as the file
// draws them (rest pose, world units: static meshes through their node, skinned ones through
// their skin), within 1e-6 of the scene's bounding-box diagonal.
SharedBorders find_shared_borders(const ImportedScene& scene);

// The axis-aligned box around points given as xyz triples.
struct Box {
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  template <class T>
  void add(const std::vector<T>& xyz) {
    for (size_t k = 0; k < xyz.size(); ++k)
      lo[k % 3] = std::min(lo[k % 3], double(xyz[k])), hi[k % 3] = std::max(hi[k % 3], double(xyz[k]));
  }
  double diagonal() const;  // 0 for an empty box
};

// Every vertex of scene.meshes[i] where the file draws it in its rest pose (world units: a
// static mesh through its node, a skinned one through its skin), 3 doubles each.
std::vector<double> drawn_positions(const ImportedScene& scene, size_t i);

// Per vertex of `mesh`, 1 on an open border as the simplifier sees it (welded_mesh.h: an edge
// between points used by one triangle).
std::vector<uint8_t> open_border_vertices(const SkinnedMesh& mesh);

}  // namespace poselod
