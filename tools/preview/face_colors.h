// SPDX-License-Identifier: MIT
#pragma once

// The face colourings of preview panels (PreviewPanel::face_colors), one colour per triangle.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "preview/raycast_renderer.h"

namespace poselod {

// Flat: one colour for every face.
std::vector<Rgb> flat_colors(size_t triangle_count, Rgb color = {200, 180, 160});
// Random per face (a hash of the face index and `seed`), to show the triangulation.
std::vector<Rgb> random_colors(size_t triangle_count, uint32_t seed = 1);
// By face area on a log scale, as in the paper's figures: blue where faces are as small as
// `reference_area` (e.g. the original mesh's median face area) or smaller, red at
// `reference_area * 10^decades` and above (the most simplified), through green and yellow.
std::vector<Rgb> area_colors(const std::vector<float>& positions, const std::vector<uint32_t>& indices,
                             double reference_area, double decades = 3.0);
// Heat map of per-face values: white-blue at 0, through yellow, to red at `max_value` and above.
std::vector<Rgb> heat_colors(const std::vector<float>& values, double max_value);

}  // namespace poselod
