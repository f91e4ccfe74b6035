// SPDX-License-Identifier: MIT
// The checks a collapse must pass when it is taken from the queue: the wedge mapping, a kept
// triangle, the link condition (no fold-over of the topology) and no face degenerating or turning
// over, in the reference pose and in each flip-check pose.
#include "internal/collapse_engine.h"

#include <algorithm>
#include <cstring>

#include "internal/collapse_math.h"

namespace poselod {
namespace internal {

void CollapseEngine::skin_check(const InfluenceSet& infl, const double w[3], float* out) const {
  for (size_t k = 0; k < check_count_; ++k) {
    double m[12];
    setup_.check_poses->blend(k, infl.joint, infl.weight, infl.count, m);
    for (int r = 0; r < 3; ++r) out[k * 3 + r] = float(m[r * 4] * w[0] + m[r * 4 + 1] * w[1] + m[r * 4 + 2] * w[2] + m[r * 4 + 3]);
  }
}

bool CollapseEngine::link_condition(uint32_t u, uint32_t v, const EdgeScan& scan) {
  if (mark_generation_ > 0xfffffff0u) {
    std::fill(mark_.begin(), mark_.end(), 0u);
    mark_generation_ = 0;
  }
  const uint32_t g1 = ++mark_generation_, g2 = ++mark_generation_;
  for (uint32_t k = adj_offset_[u], e = k + adj_count_[u]; k < e; ++k)
    for (int c = 0; c < 3; ++c) {
      const uint32_t q = tri_points_[adjacency_[k] * 3 + c];
      if (q != u) mark_[q] = g1;
    }
  int common = 0;
  for (uint32_t k = adj_offset_[v], e = k + adj_count_[v]; k < e; ++k)
    for (int c = 0; c < 3; ++c) {
      const uint32_t q = tri_points_[adjacency_[k] * 3 + c];
      if (q != v && q != u && mark_[q] == g1) {
        mark_[q] = g2;
        ++common;
      }
    }
  const int ne = int(scan.count);
  const uint32_t* et = scan.tri;
  if (common != ne) return false;
  if (ne == 2) {
    // Tetrahedron-like pockets: both u and v have a triangle on the two opposite points.
    uint32_t opp[2];
    for (int i = 0; i < 2; ++i)
      for (int c = 0; c < 3; ++c) {
        const uint32_t q = tri_points_[et[i] * 3 + c];
        if (q != u && q != v) opp[i] = q;
      }
    auto has_face = [&](uint32_t p, uint32_t other) {
      for (uint32_t k = adj_offset_[p], e = k + adj_count_[p]; k < e; ++k) {
        const uint32_t* tp = &tri_points_[size_t(adjacency_[k]) * 3];
        const bool has_other = tp[0] == other || tp[1] == other || tp[2] == other;
        const bool has_c = tp[0] == opp[0] || tp[1] == opp[0] || tp[2] == opp[0];
        const bool has_d = tp[0] == opp[1] || tp[1] == opp[1] || tp[2] == opp[1];
        if (!has_other && has_c && has_d) return true;
      }
      return false;
    };
    if (has_face(u, v) && has_face(v, u)) return false;
  }
  return true;
}

bool CollapseEngine::geometry_ok(const Candidate& c, const InfluenceSet& infl) {
  const double w[3] = {c.pos[0], c.pos[1], c.pos[2]};
  const Vec3 moved = load3(w);
  float* wp = check_scratch_.data();  // the new point in each check pose
  const bool checks = check_count_ > 0;
  if (checks) {
    if (c.moves || c.t < 1.0)
      skin_check(infl, w, wp);
    else
      std::memcpy(wp, &check_pos_[size_t(c.keep) * check_count_ * 3], check_count_ * 3 * sizeof(float));
  }
  const uint32_t sides[2] = {c.remove, c.keep};
  for (int side = 0; side < (c.moves ? 2 : 1); ++side) {
    const uint32_t p = sides[side], other = sides[1 - side];
    for (uint32_t k = adj_offset_[p], e = k + adj_count_[p]; k < e; ++k) {
      const uint32_t t = adjacency_[k];
      const uint32_t* tp = &tri_points_[size_t(t) * 3];
      if (tp[0] == other || tp[1] == other || tp[2] == other) continue;  // vanishes
      Vec3 before[3], after[3];
      for (int i = 0; i < 3; ++i) {
        const uint32_t q = tp[i];
        before[i] = Vec3(x_[q], y_[q], z_[q]);
        after[i] = q == p ? moved : before[i];
      }
      const Vec3 n0 = triangle_normal(before[0], before[1], before[2]);
      const Vec3 n1 = triangle_normal(after[0], after[1], after[2]);
      if (!(glm::dot(n1, n1) > 1e-24)) return false;  // degenerate in the reference pose
      if (glm::dot(n0, n1) <= 0.0) return false;       // turned by 90 degrees or more
      for (size_t k2 = 0; k2 < check_count_; ++k2) {
        Vec3 pb[3], pa[3];
        for (int i = 0; i < 3; ++i) {
          const float* src = &check_pos_[(size_t(tp[i]) * check_count_ + k2) * 3];
          pb[i] = Vec3(src[0], src[1], src[2]);
          pa[i] = tp[i] == p ? Vec3(wp[k2 * 3 + 0], wp[k2 * 3 + 1], wp[k2 * 3 + 2]) : pb[i];
        }
        const Vec3 m0 = triangle_normal(pb[0], pb[1], pb[2]);
        const Vec3 m1 = triangle_normal(pa[0], pa[1], pa[2]);
        if (!(glm::dot(m0, m0) > 1e-24)) continue;  // already degenerate in this pose
        if (glm::dot(m0, m1) < 0.0) return false;  // flips in a sampled pose
      }
    }
  }
  return true;
}

bool CollapseEngine::valid(const Candidate& c, WedgeMap* map) {
  EdgeScan scan;
  scan_edge(c.remove, c.keep, &scan);
  const int ne = int(scan.count);
  if (ne < 1 || ne > 2) return false;
  if (!can_move(c.remove, c.keep, ne == 1, scan, map)) return false;
  // The kept point must keep a triangle: a collapse that removes the last triangles of a piece
  // would leave its vertices without a parent in the progressive mesh (and the piece gone).
  if (adj_count_[c.remove] + adj_count_[c.keep] == 2 * uint32_t(ne)) return false;
  if (!link_condition(c.remove, c.keep, scan)) return false;
  return geometry_ok(c, blended(c));
}

}  // namespace internal
}  // namespace poselod
