// SPDX-License-Identifier: MIT
#include "level_errors.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "surface_distance.h"

namespace poselod {
namespace {


// Area samples plus (a capped, evenly strided subset of) the vertices the triangles use.
std::vector<float> probe_points(const std::vector<float>& positions, const std::vector<uint32_t>& indices, size_t samples,
                                size_t vertex_samples, uint64_t seed) {
  std::vector<float> points = sample_surface(positions, indices, samples, seed);
  std::vector<uint8_t> used(positions.size() / 3, 0);
  for (uint32_t i : indices) used[i] = 1;
  std::vector<uint32_t> vertices;
  for (uint32_t v = 0; v < used.size(); ++v)
    if (used[v]) vertices.push_back(v);
  const size_t take = std::min(vertices.size(), vertex_samples);
  for (size_t k = 0; k < take; ++k) {
    const uint32_t v = vertices[k * vertices.size() / take];
    points.insert(points.end(), &positions[size_t(v) * 3], &positions[size_t(v) * 3 + 3]);
  }
  return points;
}

double diagonal(const std::vector<float>& positions) {
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < positions.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], positions[i]);
    hi[i % 3] = std::max(hi[i % 3], positions[i]);
  }
  double d2 = 0;
  for (int k = 0; k < 3; ++k) d2 += double(hi[k] - lo[k]) * double(hi[k] - lo[k]);
  return std::sqrt(d2);
}

}  // namespace

std::vector<float> skin_positions(const SkinnedMesh& m, const SkinningPoses* poses, size_t pose) {
  const size_t nv = m.vertex_count();
  std::vector<float> out(nv * 3);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nv, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v) {
      const double p[3] = {m.x[v], m.y[v], m.z[v]};
      double k[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
      if (poses && m.influence_count > 0) {
        uint16_t joints[kMaxInfluences];
        float weights[kMaxInfluences];
        for (uint32_t s = 0; s < m.influence_count; ++s) joints[s] = m.joints[s][v], weights[s] = m.weights[s][v];
        poses->blend(pose, joints, weights, m.influence_count, k);
      }
      for (int c = 0; c < 3; ++c) out[v * 3 + size_t(c)] = float(k[c * 4] * p[0] + k[c * 4 + 1] * p[1] + k[c * 4 + 2] * p[2] + k[c * 4 + 3]);
    }
  });
  return out;
}

std::vector<uint32_t> log_uniform_levels(const ProgressiveMeshData& data, uint32_t count) {
  const ProgressiveMeshView view = data.view();
  std::vector<uint32_t> out = {0, data.split_count};
  const double t0 = std::max(1u, view.triangles_at(0)), t1 = std::max(1u, view.triangles_at(data.split_count));
  for (uint32_t i = 1; i + 1 < count; ++i) {
    const double t = t0 * std::pow(t1 / t0, double(i) / double(count - 1));
    out.push_back(view.splits_for_triangles(uint32_t(std::llround(t))));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool measure_level_errors(const ProgressiveMeshData& data, const SkinningPoses* poses, const LevelErrorOptions& options,
                          std::vector<LevelError>* out, std::string* error) {
  out->clear();
  std::vector<uint32_t> levels = log_uniform_levels(data, std::max(2u, options.levels));
  for (uint32_t s : options.extra_splits) levels.push_back(std::min(s, data.split_count));
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());

  std::vector<size_t> pose_ids;
  const size_t available = poses ? poses->pose_count : 1;
  const size_t take = std::min<size_t>(available, std::max(1u, options.poses));
  for (size_t k = 0; k < take; ++k) pose_ids.push_back(k * available / take);

  // Every level's geometry, kept for all poses: positions, influences and triangles only (the
  // other attributes and the materials play no part in the distance), through one playback.
  // The last level is the full mesh (levels ascend and end at split_count).
  std::vector<SkinnedMesh> meshes = level_meshes(data, levels, true);
  const SkinnedMesh full = std::move(meshes.back());
  meshes.back() = SkinnedMesh();
  if (full.triangle_count() == 0) {
    *error = "the progressive mesh has no triangles";
    return false;
  }
  // worst[l]: the largest distance of level l over the poses so far. A level is measured only
  // against the floor it has to beat: the table keeps max over finer levels and poses anyway (the
  // monotone pass below), so a distance at or below that floor cannot change it. Levels go from
  // fine to coarse so the floor grows as it is needed.
  std::vector<double> worst(levels.size(), 0.0);
  const size_t vertex_samples = options.vertex_samples > 0 ? options.vertex_samples : options.samples;
  for (size_t p : pose_ids) {
    const std::vector<float> ref = skin_positions(full, poses, p);
    SurfaceIndex ref_index;
    if (!ref_index.build(ref, full.indices, error, SurfaceIndex::Build::kFast)) return false;
    const std::vector<float> ref_points = probe_points(ref, full.indices, options.samples, vertex_samples, options.seed + p);
    double floor = 0;  // max of worst[] over the finer levels
    for (size_t l = levels.size(); l-- > 0;) {
      if (levels[l] == data.split_count) continue;
      floor = std::max(floor, worst[l]);
      if (meshes[l].triangle_count() == 0) {  // nothing left: as far off as the whole mesh is wide
        worst[l] = std::max(worst[l], diagonal(ref));
      } else {
        const std::vector<float> pos = skin_positions(meshes[l], poses, p);
        SurfaceIndex index;
        if (!index.build(pos, meshes[l].indices, error, SurfaceIndex::Build::kFast)) return false;
        const std::vector<float> points = probe_points(pos, meshes[l].indices, options.samples, vertex_samples, options.seed + p + 7919);
        const double h = ref_index.max_distance(points.data(), points.size() / 3, floor);
        worst[l] = std::max(worst[l], index.max_distance(ref_points.data(), ref_points.size() / 3, h));
      }
      floor = std::max(floor, worst[l]);
    }
  }
  // Monotone: from the full mesh down, a coarser level keeps at least the error of finer ones.
  for (size_t l = levels.size() - 1; l-- > 0;) worst[l] = std::max(worst[l], worst[l + 1]);
  const ProgressiveMeshView view = data.view();
  for (size_t l = 0; l < levels.size(); ++l)
    out->push_back({levels[l], view.triangles_at(levels[l]), levels[l] == data.split_count ? 0.0f : float(worst[l])});
  return true;
}

}  // namespace poselod
