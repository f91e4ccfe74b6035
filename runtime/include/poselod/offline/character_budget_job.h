// SPDX-License-Identifier: MIT
#pragma once

// CharacterBudgetJob: one error budget for all the meshes of a character. Each mesh comes as its
// whole collapse sequence (a progressive mesh from its base to full detail); the job picks, per
// mesh, how many of its vertex splits to keep so that every mesh ends at about the same error,
// as if one priority queue had ordered the collapses of all meshes together:
//
//   Going from the base meshes towards full detail, splits are applied in order of decreasing
//   error of the level they refine (scaled to the character's units by each mesh's
//   `error_scale`; ties go to the lower mesh index, then to the earlier split). First every split
//   whose level error exceeds `max_error` (no mesh stays above the error limit), then the others
//   for as long as the character's triangles stay at or below `target_triangle_count`; the first
//   split that would exceed the target ends the job. Within a mesh this is its own order (its
//   level errors do not increase towards full detail), so each mesh's result is one of its levels.
//
// A mesh with a finite `removal_error` (a small closed piece: the error of not drawing it at all)
// may also be left out: it starts removed when removal_error is within max_error, and coming back
// at its base (or the level the error limit needs) is one more step, ordered by removal_error
// like a split. So a mesh stays removed only when its removal costs less than the error at which
// the job ends (`removed`, 0 triangles, its error the removal error).
//
// A target of 0 means "no triangle limit" (only the error limit applies: with max_error infinite
// every mesh stays at its base). The result can lie above the target when the base meshes alone
// exceed it, or when the error limit forces splits: `reached_target` says which.
//
// Cost: O(S log M) for S splits over M meshes. Deterministic; reads its inputs only.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "poselod/base/status.h"
#include "poselod/playback/progressive_mesh.h"

namespace poselod {

struct BudgetMesh {
  ProgressiveMeshView levels;  // must validate(); not owned
  double error_scale = 1.0;    // the mesh's error units in the character's units (> 0, finite)
  double removal_error = std::numeric_limits<double>::infinity();  // character units; infinity: never removed
};

struct CharacterBudget {
  std::vector<uint32_t> split_counts;  // per mesh: the splits to keep (0 = its base)
  std::vector<double> errors;          // per mesh: its level's error (removed: its removal error), character units
  std::vector<uint8_t> removed;        // per mesh: 1 when left out (split_counts then 0)
  size_t triangle_count = 0;           // over all meshes at those levels
  bool reached_target = false;         // triangle_count <= target (or no target)
};

struct CharacterBudgetJob {
  // Fails with kInvalidArgument (message in `out_message` when not null) if `out` is null, a
  // mesh's levels fail validate(), an error_scale is not positive and finite, a removal_error is
  // negative or NaN, or max_error is negative or NaN.
  Status validate(std::string* out_message = nullptr) const;
  Status run(std::string* out_message = nullptr) const;  // validate() first; `out` untouched on failure

  std::vector<BudgetMesh> meshes;
  size_t target_triangle_count = 0;  // 0: no triangle limit
  double max_error = std::numeric_limits<double>::infinity();  // character units

  CharacterBudget* out = nullptr;
};

}  // namespace poselod
