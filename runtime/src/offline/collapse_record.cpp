// SPDX-License-Identifier: MIT
// The collapse log: for each collapse, what the progressive mesh needs to undo it (removed and
// changed wedges with their data before and after, killed triangles, moved corners), and the base
// mesh left at the end.
#include "internal/collapse_engine.h"

#include <algorithm>

#include "poselod/base/assert.h"

namespace poselod {
namespace internal {

// The log's view of a collapse, before it: every wedge it can remove or change (the removed point's
// mapped wedges, the kept point's wedges and those of the triangles on the edge), with its data.
void CollapseEngine::record_before(const Candidate& c, const WedgeMap& map) {
  const uint32_t u = c.remove, v = c.keep;
  const uint32_t stride = float_stride_, slots = setup_.mesh->influence_count;
  CollapseScratch& sc = scratch_;
  std::vector<uint32_t>& touched = sc.touched;
  std::vector<float>& before_floats = sc.before_floats;
  std::vector<uint16_t>& before_joints = sc.before_joints;
  std::vector<float>& before_weights = sc.before_weights;
  touched.clear();
  for (uint32_t i = 0; i < map.count; ++i) touched.push_back(map.from[i]);
  std::vector<uint32_t>& kept = sc.kept;
  wedges_of(v, &kept);
  touched.insert(touched.end(), kept.begin(), kept.end());
  for (uint32_t k = adj_offset_[u], e = k + adj_count_[u]; k < e; ++k) {
    const uint32_t* tp = &tri_points_[size_t(adjacency_[k]) * 3];
    if (tp[0] == v || tp[1] == v || tp[2] == v)
      touched.insert(touched.end(), &tri_wedges_[size_t(adjacency_[k]) * 3], &tri_wedges_[size_t(adjacency_[k]) * 3] + 3);
  }
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  before_floats.resize(touched.size() * stride);
  before_joints.resize(touched.size() * slots);
  before_weights.resize(touched.size() * slots);
  for (size_t i = 0; i < touched.size(); ++i)
    output_vertex(touched[i], &before_floats[i * stride], slots ? &before_joints[i * slots] : nullptr,
                  slots ? &before_weights[i * slots] : nullptr);
}

// The log's view after it: touched wedges that left the mesh (with the parent they fall back to)
// and those whose data changed, then the collapse's error and the offsets that close its record.
void CollapseEngine::record_after(const Candidate& c, const WedgeMap& map, double error) {
  CollapseLog* log = setup_.log;
  const uint32_t u = c.remove, v = c.keep;
  const uint32_t stride = float_stride_, slots = setup_.mesh->influence_count;
  CollapseScratch& sc = scratch_;
  const std::vector<uint32_t>& touched = sc.touched;
  const std::vector<float>& before_floats = sc.before_floats;
  const std::vector<uint16_t>& before_joints = sc.before_joints;
  const std::vector<float>& before_weights = sc.before_weights;
  // Touched wedges that no triangle uses any more left the mesh (the removed point's, and any
  // other wedge whose last triangles vanished); the others may have changed (optimal placement).
  std::vector<uint32_t>& live = sc.live;
  std::vector<float>& now = sc.now;
  std::vector<uint16_t>& now_joints = sc.now_joints;
  std::vector<float>& now_weights = sc.now_weights;
  now.resize(stride);
  now_joints.resize(slots);
  now_weights.resize(slots);
  std::vector<uint32_t>& kept_live = sc.kept_live;
  wedges_of(v, &kept_live);
  POSELOD_ASSERT(!kept_live.empty(), "the kept point has no triangle left");
  for (size_t i = 0; i < touched.size(); ++i) {
    const uint32_t wedge = touched[i], point = setup_.welded->point_of_vertex[wedge];
    wedges_of(point, &live);
    const bool alive = point != u && std::binary_search(live.begin(), live.end(), wedge);
    if (!alive) {
      // The parent must be present at the coarser level: the wedge it maps to when that one
      // lives on, else a live wedge of its own point, else one of the kept point's (which
      // keeps a triangle: valid() makes sure).
      uint32_t parent = ~0u;
      for (uint32_t k = 0; k < map.count; ++k)
        if (map.from[k] == wedge) parent = map.to[k];
      if (parent != ~0u && !std::binary_search(kept_live.begin(), kept_live.end(), parent)) parent = ~0u;
      if (parent == ~0u && point != u && !live.empty()) parent = live[0];
      if (parent == ~0u) parent = kept_live[0];
      log->removed_wedge.push_back(wedge);
      log->removed_parent.push_back(parent);
      log->removed_floats.insert(log->removed_floats.end(), before_floats.begin() + long(i * stride),
                                 before_floats.begin() + long((i + 1) * stride));
      log->removed_joints.insert(log->removed_joints.end(), before_joints.begin() + long(i * slots),
                                 before_joints.begin() + long((i + 1) * slots));
      log->removed_weights.insert(log->removed_weights.end(), before_weights.begin() + long(i * slots),
                                  before_weights.begin() + long((i + 1) * slots));
      continue;
    }
    output_vertex(wedge, now.data(), now_joints.data(), now_weights.data());
    const bool same = std::equal(now.begin(), now.end(), before_floats.begin() + long(i * stride)) &&
                      std::equal(now_joints.begin(), now_joints.end(), before_joints.begin() + long(i * slots)) &&
                      std::equal(now_weights.begin(), now_weights.end(), before_weights.begin() + long(i * slots));
    if (same) continue;
    log->update_wedge.push_back(wedge);
    log->update_fine_floats.insert(log->update_fine_floats.end(), before_floats.begin() + long(i * stride),
                                   before_floats.begin() + long((i + 1) * stride));
    log->update_coarse_floats.insert(log->update_coarse_floats.end(), now.begin(), now.end());
    log->update_fine_joints.insert(log->update_fine_joints.end(), before_joints.begin() + long(i * slots),
                                   before_joints.begin() + long((i + 1) * slots));
    log->update_coarse_joints.insert(log->update_coarse_joints.end(), now_joints.begin(), now_joints.end());
    log->update_fine_weights.insert(log->update_fine_weights.end(), before_weights.begin() + long(i * slots),
                                    before_weights.begin() + long((i + 1) * slots));
    log->update_coarse_weights.insert(log->update_coarse_weights.end(), now_weights.begin(), now_weights.end());
  }
  log->error.push_back(float(error));
  log->removed_offsets.push_back(uint32_t(log->removed_wedge.size()));
  log->killed_offsets.push_back(uint32_t(log->killed_triangle.size()));
  log->corner_offsets.push_back(uint32_t(log->corner_triangle.size()));
  log->update_offsets.push_back(uint32_t(log->update_wedge.size()));
}

void CollapseEngine::finish_log() const {
  CollapseLog* log = setup_.log;
  if (!log) return;
  const uint32_t stride = float_stride_, slots = setup_.mesh->influence_count;
  std::vector<uint8_t> used(setup_.mesh->vertex_count(), 0);
  for (size_t t = 0; t < tri_alive_.size(); ++t) {
    if (!tri_alive_[t]) continue;
    log->base_triangle.push_back(uint32_t(t));
    for (int k = 0; k < 3; ++k) {
      log->base_corners.push_back(tri_wedges_[t * 3 + size_t(k)]);
      used[tri_wedges_[t * 3 + size_t(k)]] = 1;
    }
  }
  for (uint32_t v = 0; v < used.size(); ++v) {
    if (!used[v]) continue;
    log->base_wedge.push_back(v);
    const size_t n = log->base_wedge.size() - 1;
    log->base_floats.resize((n + 1) * stride);
    log->base_joints.resize((n + 1) * slots);
    log->base_weights.resize((n + 1) * slots);
    output_vertex(v, &log->base_floats[n * stride], slots ? &log->base_joints[n * slots] : nullptr,
                  slots ? &log->base_weights[n * slots] : nullptr);
  }
}

}  // namespace internal
}  // namespace poselod
