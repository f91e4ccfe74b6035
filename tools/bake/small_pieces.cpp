// SPDX-License-Identifier: MIT
#include "small_pieces.h"

#include <algorithm>
#include <cmath>

#include "measure/level_errors.h"
#include "shared_borders.h"

namespace poselod {

double removal_error(const BakeInput& in, size_t i, const SkinningPoses* poses) {
  const MeshSource& src = in.scene.meshes[i];
  Box rest_box;
  rest_box.add(drawn_positions(in.scene, i));
  const double rest = rest_box.diagonal();
  if (!(in.diagonal > 0) || !(rest < 0.1 * in.diagonal)) return HUGE_VAL;  // not small
  const std::vector<uint8_t> border = open_border_vertices(src.geometry);
  if (std::find(border.begin(), border.end(), 1) != border.end()) return HUGE_VAL;  // not closed
  double size = rest;
  const bool skin = src.skin >= 0 && src.geometry.influence_count > 0 && poses && poses->joint_count > 0;
  for (size_t p = 0; skin && p < poses->pose_count; ++p) {
    Box posed;
    posed.add(skin_positions(src.geometry, poses, p));
    size = std::max(size, posed.diagonal());
  }
  return size;
}

}  // namespace poselod
