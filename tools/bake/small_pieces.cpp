// SPDX-License-Identifier: MIT
#include "small_pieces.h"

#include <algorithm>
#include <cmath>

#include "shared_borders.h"

namespace poselod {
namespace {

// The diagonal of the box around `xyz` (3 doubles a point).
double box_diagonal(const std::vector<double>& xyz) {
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (size_t k = 0; k < xyz.size(); ++k) lo[k % 3] = std::min(lo[k % 3], xyz[k]), hi[k % 3] = std::max(hi[k % 3], xyz[k]);
  if (xyz.empty()) return 0;
  return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

// The mesh's vertices skinned into pose p (world units).
std::vector<double> skinned(const SkinnedMesh& g, const SkinningPoses& poses, size_t p) {
  std::vector<double> out(g.vertex_count() * 3);
  uint16_t joints[kMaxInfluences];
  float weights[kMaxInfluences];
  for (size_t v = 0; v < g.vertex_count(); ++v) {
    for (uint32_t s = 0; s < g.influence_count; ++s) {
      joints[s] = g.joints[s][v] < poses.joint_count ? g.joints[s][v] : 0;
      weights[s] = g.joints[s][v] < poses.joint_count ? g.weights[s][v] : 0.0f;
    }
    double m[12];
    poses.blend(p, joints, weights, g.influence_count, m);
    const double x = g.x[v], y = g.y[v], z = g.z[v];
    for (int r = 0; r < 3; ++r) out[v * 3 + size_t(r)] = m[r * 4] * x + m[r * 4 + 1] * y + m[r * 4 + 2] * z + m[r * 4 + 3];
  }
  return out;
}

}  // namespace

double removal_error(const BakeInput& in, size_t i, const SkinningPoses* poses) {
  const MeshSource& src = in.scene.meshes[i];
  const std::vector<double> drawn = drawn_positions(in.scene, i);
  const double rest = box_diagonal(drawn);
  if (!(in.diagonal > 0) || !(rest < 0.1 * in.diagonal)) return HUGE_VAL;  // not small
  const std::vector<uint8_t> border = open_border_vertices(src.geometry);
  if (std::find(border.begin(), border.end(), 1) != border.end()) return HUGE_VAL;  // not closed
  double size = rest;
  const bool skin = src.skin >= 0 && src.geometry.influence_count > 0 && poses && poses->joint_count > 0;
  for (size_t p = 0; skin && p < poses->pose_count; ++p) size = std::max(size, box_diagonal(skinned(src.geometry, *poses, p)));
  return size;
}

}  // namespace poselod
