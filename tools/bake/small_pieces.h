// SPDX-License-Identifier: MIT
#pragma once

// Small closed pieces (an eye, a tooth, a stud) that the character's budget may leave out of the
// simplified glTF, or of the LOD chain's levels, when not drawing them costs less than the error
// the budget ends at (CharacterBudgetJob's removal_error), as meshoptimizer's prune option drops
// small components. `--keep-pieces` turns it off. Internal to the bake command.

#include <cstddef>

#include "bake_state.h"
#include "poselod/offline/skinning_poses.h"

namespace poselod {

// The error of leaving bake mesh i out, world units: its size (the largest bounding-box diagonal
// over the bake's poses, skinned through `poses`, or as drawn for a static mesh, which moves
// rigidly), when the mesh is one closed piece (no open border once welded) smaller than a tenth
// of the character's diagonal; infinity otherwise (never removed). `poses` may be null for a
// static mesh.
double removal_error(const BakeInput& in, size_t i, const SkinningPoses* poses);

}  // namespace poselod
