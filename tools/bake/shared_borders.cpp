// SPDX-License-Identifier: MIT
#include "shared_borders.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "poselod/offline/welded_mesh.h"

namespace poselod {

double Box::diagonal() const {
  if (!(hi[0] >= lo[0])) return 0;
  return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

std::vector<double> drawn_positions(const ImportedScene& scene, size_t i) {
  const MeshSource& src = scene.meshes[i];
  const SkinnedMesh& g = src.geometry;
  const Skeleton& sk = scene.skeleton;
  std::vector<double> out(g.vertex_count() * 3);
  const bool skinned = src.skin >= 0 && size_t(src.skin) < sk.skins.size() && g.influence_count > 0;
  std::vector<Affine3> k;
  if (skinned) {
    const Skin& skin = sk.skins[size_t(src.skin)];
    for (size_t j = 0; j < skin.joints.size(); ++j) k.push_back(sk.rest_global(skin.joints[j]) * skin.inverse_bind[j]);
  }
  const Affine3 node = src.node >= 0 && size_t(src.node) < sk.nodes.size() ? sk.rest_global(size_t(src.node))
                                                                          : Affine3::identity();
  for (size_t v = 0; v < g.vertex_count(); ++v) {
    const double p[3] = {g.x[v], g.y[v], g.z[v]};
    double* w = &out[v * 3];
    if (!skinned) {
      node.apply(p, w);
      continue;
    }
    w[0] = w[1] = w[2] = 0;
    for (uint32_t s = 0; s < g.influence_count; ++s) {
      const float weight = g.weights[s][v];
      if (!(weight > 0) || g.joints[s][v] >= k.size()) continue;
      double q[3];
      k[g.joints[s][v]].apply(p, q);
      for (int a = 0; a < 3; ++a) w[a] += weight * q[a];
    }
  }
  return out;
}

std::vector<uint8_t> open_border_vertices(const SkinnedMesh& g) {
  const WeldedMesh w = weld_mesh(g);
  std::vector<uint8_t> on_border_point(w.point_count, 0);
  for (uint32_t p : w.border_edges) on_border_point[p] = 1;
  std::vector<uint8_t> out(g.vertex_count());
  for (size_t v = 0; v < out.size(); ++v) out[v] = on_border_point[w.point_of_vertex[v]];
  return out;
}

SharedBorders find_shared_borders(const ImportedScene& scene) {
  const size_t n = scene.meshes.size();
  SharedBorders out;
  out.locked.resize(n);
  out.counts.assign(n, 0);
  std::vector<std::vector<double>> world(n);
  std::vector<std::vector<uint8_t>> border(n);
  Box box;
  for (size_t i = 0; i < n; ++i) {
    out.locked[i].assign(scene.meshes[i].geometry.vertex_count(), 0);
    world[i] = drawn_positions(scene, i);
    box.add(world[i]);
    if (n > 1) border[i] = open_border_vertices(scene.meshes[i].geometry);
  }
  out.diagonal = box.diagonal();
  if (n < 2) return out;
  const double tolerance = std::max(1e-6 * out.diagonal, 1e-12);
  // Border vertices by grid cell of the tolerance's size; a match is within the tolerance in one
  // of the 27 cells around.
  const auto cell = [&](const double* p, int dx, int dy, int dz) {
    const int64_t c[3] = {int64_t(std::floor(p[0] / tolerance)) + dx, int64_t(std::floor(p[1] / tolerance)) + dy,
                          int64_t(std::floor(p[2] / tolerance)) + dz};
    return uint64_t(c[0]) * 73856093u ^ uint64_t(c[1]) * 19349663u ^ uint64_t(c[2]) * 83492791u;
  };
  std::unordered_map<uint64_t, std::vector<std::pair<uint32_t, uint32_t>>> grid;
  for (size_t i = 0; i < n; ++i)
    for (size_t v = 0; v < border[i].size(); ++v)
      if (border[i][v]) grid[cell(&world[i][v * 3], 0, 0, 0)].push_back({uint32_t(i), uint32_t(v)});
  for (size_t i = 0; i < n; ++i)
    for (size_t v = 0; v < border[i].size(); ++v) {
      if (!border[i][v]) continue;
      const double* p = &world[i][v * 3];
      for (int d = 0; d < 27; ++d) {
        const auto it = grid.find(cell(p, d % 3 - 1, d / 3 % 3 - 1, d / 9 - 1));
        if (it == grid.end()) continue;
        for (const auto& [j, u] : it->second) {
          if (j <= i) continue;  // each pair of vertices once
          const double* q = &world[j][size_t(u) * 3];
          const double dd = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]);
          if (dd <= tolerance * tolerance) {
            out.locked[i][v] = 1;
            out.locked[j][u] = 1;
            out.pairs.push_back({uint32_t(i), j});
          }
        }
      }
    }
  for (size_t i = 0; i < n; ++i) out.counts[i] = size_t(std::count(out.locked[i].begin(), out.locked[i].end(), 1));
  std::sort(out.pairs.begin(), out.pairs.end());
  out.pairs.erase(std::unique(out.pairs.begin(), out.pairs.end()), out.pairs.end());
  return out;
}

}  // namespace poselod
