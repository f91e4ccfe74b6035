// SPDX-License-Identifier: MIT
// Performing a collapse on the working mesh: attributes interpolated, the kept point moved, the
// quadrics summed, triangles removed or moved to the kept point, versions bumped.
#include "internal/collapse_engine.h"

#include <algorithm>
#include <cmath>

#include "poselod/offline/quadric.h"

namespace poselod {
namespace internal {

void CollapseEngine::apply(const Candidate& c, const WedgeMap& map) {
  const uint32_t u = c.remove, v = c.keep;
  const InfluenceSet infl = blended(c);
  CollapseLog* log = setup_.log;
  if (log) record_before(c, map);

  // Attributes of the kept wedges: interpolate towards the removed wedge they absorb.
  if (c.t < 1.0) {
    const double t = c.t;
    for (uint32_t i = 0; i < map.count; ++i) {
      bool first = true;
      for (uint32_t k = 0; k < i; ++k) first &= map.to[k] != map.to[i];
      if (!first) continue;
      const uint32_t from = map.from[i], to = map.to[i];
      for (VertexAttribute& a : attributes_) {
        const uint32_t nc = a.component_count;
        float* dst = &a.values[size_t(to) * nc];
        const float* src = &a.values[size_t(from) * nc];
        if (a.kind == AttributeKind::kDiscrete) {
          if (t < 0.5) std::copy(src, src + nc, dst);
          continue;
        }
        const float keep_w = nc == 4 ? dst[3] : 0.0f;
        for (uint32_t k = 0; k < nc; ++k) dst[k] = float((1.0 - t) * src[k] + t * dst[k]);
        if (a.kind == AttributeKind::kNormal || a.kind == AttributeKind::kTangent) {
          const double len = std::sqrt(double(dst[0]) * dst[0] + double(dst[1]) * dst[1] + double(dst[2]) * dst[2]);
          if (len > 0)
            for (int k = 0; k < 3; ++k) dst[k] = float(dst[k] / len);
        }
        if (a.kind == AttributeKind::kTangent && nc == 4) dst[3] = t >= 0.5 ? keep_w : src[3];
      }
    }
    influences_[v] = infl;
    moved_[v] = 1;
  }
  if (c.moves) {
    x_[v] = c.pos[0];
    y_[v] = c.pos[1];
    z_[v] = c.pos[2];
    moved_[v] = 1;
  }
  if ((c.moves || c.t < 1.0) && check_count_ > 0) skin_check(infl, c.pos, &check_pos_[size_t(v) * check_count_ * 3]);

  const size_t q_stride = setup_.quadric_slices * kQuadricCoeffCount;
  for (size_t k = 0; k < q_stride; ++k) quadrics_[size_t(v) * q_stride + k] += quadrics_[size_t(u) * q_stride + k];

  // Triangles around u: the two on the edge vanish, the rest move to v with mapped wedges.
  std::vector<uint32_t>& list = scratch_.list;
  list.assign(adjacency_.begin() + adj_offset_[u], adjacency_.begin() + adj_offset_[u] + adj_count_[u]);
  for (uint32_t t : list) {
    uint32_t* tp = &tri_points_[size_t(t) * 3];
    uint32_t* tw = &tri_wedges_[size_t(t) * 3];
    if (tp[0] == v || tp[1] == v || tp[2] == v) {
      if (log) {
        log->killed_triangle.push_back(t);
        log->killed_corners.insert(log->killed_corners.end(), tw, tw + 3);
      }
      tri_alive_[t] = 0;
      --alive_triangle_count_;
      for (int k = 0; k < 3; ++k)
        if (tp[k] != u) adjacency_remove(tp[k], t);
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      if (tp[k] != u) continue;
      tp[k] = v;
      const uint32_t from = tw[k];
      for (uint32_t i = 0; i < map.count; ++i)
        if (map.from[i] == tw[k]) {
          tw[k] = map.to[i];
          break;
        }
      if (log) {
        log->corner_triangle.push_back(t);
        log->corner_k.push_back(uint8_t(k));
        log->corner_from.push_back(from);
        log->corner_to.push_back(tw[k]);
      }
    }
    adjacency_push(v, t);
  }
  adj_count_[u] = 0;
  point_alive_[u] = 0;
  ++version_[u];
  ++version_[v];
  const double error = std::sqrt(c.cost) * setup_.scale;
  max_error_ = std::max(max_error_, error);
  records_.push_back({u, v, float(error)});
  if (log) record_after(c, map, error);
}

void CollapseEngine::adjacency_push(uint32_t p, uint32_t t) {
  if (adj_count_[p] == adj_capacity_[p]) {
    const uint32_t capacity = adj_capacity_[p] * 2 + 4;
    const uint32_t offset = uint32_t(adjacency_.size());
    adjacency_.resize(adjacency_.size() + capacity);
    std::copy(adjacency_.begin() + adj_offset_[p], adjacency_.begin() + adj_offset_[p] + adj_count_[p], adjacency_.begin() + offset);
    adj_offset_[p] = offset;
    adj_capacity_[p] = capacity;
  }
  adjacency_[adj_offset_[p] + adj_count_[p]++] = t;
}

void CollapseEngine::adjacency_remove(uint32_t p, uint32_t t) {
  uint32_t* list = &adjacency_[adj_offset_[p]];
  const uint32_t n = adj_count_[p];
  for (uint32_t i = 0; i < n; ++i) {
    if (list[i] == t) {
      std::copy(list + i + 1, list + n, list + i);  // keep ascending order of insertion
      --adj_count_[p];
      return;
    }
  }
}

void CollapseEngine::wedges_of(uint32_t p, std::vector<uint32_t>* out) const {
  out->clear();
  for (uint32_t k = adj_offset_[p], e = k + adj_count_[p]; k < e; ++k)
    for (int c = 0; c < 3; ++c)
      if (tri_points_[size_t(adjacency_[k]) * 3 + size_t(c)] == p) out->push_back(tri_wedges_[size_t(adjacency_[k]) * 3 + size_t(c)]);
  std::sort(out->begin(), out->end());
  out->erase(std::unique(out->begin(), out->end()), out->end());
}

}  // namespace internal
}  // namespace poselod
