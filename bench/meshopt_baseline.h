// SPDX-License-Identifier: MIT
#pragma once

// The meshoptimizer baseline (Debian libmeshoptimizer-dev): meshopt_simplify on each mesh's
// bind-pose positions (all primitives together, so seams and primitive boundaries are seen as
// meshoptimizer sees them), no error limit, to ratio * triangles; the result is a subset of the
// input vertices, so skin weights and attributes are carried as they are. Each output triangle
// keeps the primitive its vertices came from. A mesh meshopt_simplify would remove entirely (a
// small closed piece whose share of the target rounds to nothing) is kept whole.

#include <string>
#include <vector>

#include "gltf/gltf_import.h"

namespace poselod {

void meshopt_simplify_scene(const ImportedScene& scene, double ratio, std::vector<SkinnedMesh>* out);

// meshoptimizer's version, e.g. "0.18".
std::string meshopt_version();

}  // namespace poselod
