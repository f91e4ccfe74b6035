// SPDX-License-Identifier: MIT
#pragma once

// The bake's character-wide budget: --ratio, --triangles and --max-error apply to the whole file,
// and the triangles go where the pose-aware error is lowest over all its meshes. Every mesh is
// collapsed to its base with its whole collapse sequence kept; CharacterBudgetJob then picks each
// mesh's level as one priority over all meshes' collapses would (offline/character_budget_job.h),
// with each mesh's errors in world units (mesh_error_scale). A file with one mesh, or --per-mesh,
// keeps the per-mesh path. Internal to the bake command.

#include <cstddef>
#include <string>
#include <vector>

#include "bake_command.h"
#include "bake_state.h"

namespace poselod {

// Whether the bake shares one budget over its meshes: more than one mesh, and not --per-mesh.
bool uses_character_budget(const BakeOptions& options, const ImportedScene& scene);

// World units per model unit of mesh `i` as the file draws it (the nodes' rest transforms): for a
// static mesh the scale of its node's global transform; for a skinned mesh that of the skinning
// matrix (joint global times inverse bind) of the joint with the most weight. The cube root of the linear part's
// determinant; 1 when that is not positive and finite.
double mesh_error_scale(const ImportedScene& scene, size_t i);

// The error ceiling of the bake (BakeInput::ceiling and ceiling_source): --max-error, else
// --max-error-relative or (without --per-mesh) kDefaultMaxErrorRelative times the character's
// bind-pose bounding-box diagonal as drawn (BakeInput::diagonal, world units); none with
// --per-mesh alone.
void choose_ceiling(const BakeOptions& options, BakeInput* in);

// "an error of E (P% of the character's size)" for world-unit error `e`, and "the error ceiling
// of C (P% of the character's size; how it was set; --max-error inf lifts it)".
std::string describe_error(const BakeInput& in, double e);
std::string describe_ceiling(const BakeInput& in);

// The character's triangle target: --triangles, or --ratio of every mesh's triangles.
size_t character_target(const BakeOptions& options, const ImportedScene& scene);

// Takes each mesh's level from its chain (r->chains, every mesh collapsed to its base): the
// simplified meshes, the reports' triangle and vertex counts, each mesh's level error (world
// units) and why it stopped there; a warning naming the meshes that kept the character above its
// target. False with a message when the budget cannot be computed (a chain that does not validate).
bool apply_character_budget(const BakeOptions& options, BakeInput* in, BakeResults* r, std::string* error);

// A --lods level that leaves the mesh out (a small closed piece, small_pieces.h).
constexpr uint32_t kRemovedLevel = 0xffffffffu;

// The --lods levels under the character's budget: per mesh, per level, the splits of the level
// that holds `ratio` of the character's triangles, or kRemovedLevel where that level leaves the
// mesh out (its removal costs less than the level's error).
bool character_lod_splits(const BakeOptions& options, const BakeInput& in, const BakeResults& r,
                          std::vector<std::vector<uint32_t>>* splits, std::string* error);

}  // namespace poselod
