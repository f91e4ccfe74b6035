// SPDX-License-Identifier: MIT
#pragma once

// How many area samples each mesh's measured level errors take (LevelErrorOptions::samples). A
// character's meshes share the samples one mesh would get, in proportion to their surface area
// as the file draws them (rest pose, world units): a character in fifty pieces is measured at the
// sample density, and about the cost, of the same character in one piece, where one sample count
// per mesh made it fifty times the work. Internal to the bake command.

#include <cstddef>
#include <vector>

#include "gltf/gltf_import.h"

namespace poselod {

// The fewest area samples a mesh's level errors take, however small its share.
constexpr size_t kMinLevelSamples = 200;

// Per mesh of `scene`: `samples` times its share of the scene's drawn surface area, at least
// kMinLevelSamples and at most `samples` (`samples` itself for a scene of one mesh, or when no
// mesh has area).
std::vector<size_t> level_sample_counts(const ImportedScene& scene, size_t samples);

}  // namespace poselod
