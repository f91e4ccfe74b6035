// SPDX-License-Identifier: MIT
// Greedy quadric edge collapse: Garland & Heckbert, "Surface simplification using quadric error
// metrics" (SIGGRAPH 1997), with the pose-independent quadrics and weight rule of DeCoro &
// Rusinkiewicz, "Pose-independent simplification of articulated meshes" (I3D 2005), and the
// per-pose cost of Mohr & Gleicher, "Deformation sensitive decimation" (2003) as a baseline.
// The heap uses lazy invalidation: an entry carries the version stamps of its two points and is
// dropped when either point has changed since it was pushed.
#include "internal/collapse_engine.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "poselod/base/assert.h"
#include "internal/parallel.h"
#include "poselod/offline/quadric.h"

namespace poselod {
namespace internal {
namespace {

constexpr uint8_t kLevelFree = 0;     // interior point with a single wedge
constexpr uint8_t kLevelFeature = 1;  // border or seam point: moves only along its feature
constexpr uint8_t kLevelLocked = 2;   // never moves
// Sweeps over all edges when the queue runs dry: the first, then one more each time collapses
// became possible again (an edge whose link condition or flip check failed can pass after its
// neighbourhood changed). Real meshes need a handful; the cap bounds adversarial ones.
constexpr size_t kMaxSweeps = 64;

void cross(const double a[3], const double b[3], const double c[3], double n[3]) {
  const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  n[0] = e1[1] * e2[2] - e1[2] * e2[1];
  n[1] = e1[2] * e2[0] - e1[0] * e2[2];
  n[2] = e1[0] * e2[1] - e1[1] * e2[0];
}

double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Sum of two stored quadrics (11 floats each) in double precision.
Quadric sum_quadrics(const float* a, const float* b) {
  Quadric q;
  q.a00 = double(a[kA00]) + b[kA00]; q.a11 = double(a[kA11]) + b[kA11]; q.a22 = double(a[kA22]) + b[kA22];
  q.a01 = double(a[kA01]) + b[kA01]; q.a02 = double(a[kA02]) + b[kA02]; q.a12 = double(a[kA12]) + b[kA12];
  q.b0 = double(a[kB0]) + b[kB0]; q.b1 = double(a[kB1]) + b[kB1]; q.b2 = double(a[kB2]) + b[kB2];
  q.c = double(a[kC]) + b[kC]; q.w = double(a[kW]) + b[kW];
  return q;
}

double distance(const double a[3], const double b[3]) {
  const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return std::sqrt(dot3(d, d));
}

}  // namespace

CollapseEngine::CollapseEngine(EngineSetup setup) : s_(std::move(setup)) {
  const WeldedMesh& w = *s_.welded;
  const SkinnedMesh& mesh = *s_.mesh;
  point_count_ = w.point_count;
  slot_count_ = w.influence_count;
  const size_t np = point_count_;

  x_.resize(np);
  y_.resize(np);
  z_.resize(np);
  for (size_t p = 0; p < np; ++p) {
    x_[p] = (double(w.x[p]) - s_.center[0]) / s_.scale;
    y_[p] = (double(w.y[p]) - s_.center[1]) / s_.scale;
    z_[p] = (double(w.z[p]) - s_.center[2]) / s_.scale;
  }
  alive_.assign(np, 1);
  moved_.assign(np, 0);
  stamp_.assign(np, 0);
  infl_.resize(np);
  for (size_t p = 0; p < np; ++p) {
    InfluenceSet in;
    in.count = slot_count_;
    for (uint32_t k = 0; k < slot_count_; ++k) {
      in.joint[k] = w.joints[k][p];
      in.weight[k] = w.weights[k][p];
    }
    infl_[p] = normalize_influences(in, kMaxInfluences);
  }
  q_ = std::move(s_.quadrics);

  attributes_ = mesh.attributes;
  for (const VertexAttribute& a : attributes_) float_stride_ += a.component_count;
  if (CollapseLog* log = s_.log) {
    *log = CollapseLog();
    log->float_stride = float_stride_;
    log->influence_count = mesh.influence_count;
    uint32_t materials = 1;
    for (uint32_t m : mesh.materials) materials = std::max(materials, m + 1);
    log->material_count = materials;
    for (uint32_t t : w.triangle_source) log->triangle_material.push_back(mesh.materials[t]);
    for (auto* offsets : {&log->removed_offsets, &log->killed_offsets, &log->corner_offsets, &log->update_offsets})
      offsets->push_back(0);
  }

  const size_t nt = w.triangle_count();
  tri_p_ = w.triangle_points;
  tri_w_ = w.triangle_vertices;
  tri_alive_.assign(nt, 1);
  alive_triangle_count_ = nt;

  // Adjacency pool: each point's list starts with room to grow by half.
  adj_offset_.resize(np);
  adj_count_.resize(np);
  adj_capacity_.resize(np);
  size_t total = 0;
  for (size_t p = 0; p < np; ++p) {
    const uint32_t n = w.point_triangle_offsets[p + 1] - w.point_triangle_offsets[p];
    adj_offset_[p] = uint32_t(total);
    adj_count_[p] = n;
    adj_capacity_[p] = n + n / 2 + 2;
    total += adj_capacity_[p];
  }
  pool_.resize(total);
  for (size_t p = 0; p < np; ++p)
    std::copy(w.point_triangles.begin() + w.point_triangle_offsets[p],
              w.point_triangles.begin() + w.point_triangle_offsets[p + 1], pool_.begin() + adj_offset_[p]);
  mark_.assign(np, 0);

  // Posed positions for the flip check.
  if (s_.check_poses && s_.options.pose_flip_check && slot_count_ > 0) check_count_ = s_.check_poses->pose_count;
  check_pos_.resize(np * check_count_ * 3);
  check_scratch_.resize(check_count_ * 3);
  if (check_count_ > 0)
    parallel_for_blocks(np, kPointBlock, [&](size_t begin, size_t end) {
      for (size_t p = begin; p < end; ++p) {
        const double pos[3] = {x_[p], y_[p], z_[p]};
        skin_check(infl_[p], pos, &check_pos_[p * check_count_ * 3]);
      }
    });

  classify_points();
}

void CollapseEngine::skin_check(const InfluenceSet& infl, const double w[3], float* out) const {
  for (size_t k = 0; k < check_count_; ++k) {
    double m[12];
    s_.check_poses->blend(k, infl.joint, infl.weight, infl.count, m);
    for (int r = 0; r < 3; ++r) out[k * 3 + r] = float(m[r * 4] * w[0] + m[r * 4 + 1] * w[1] + m[r * 4 + 2] * w[2] + m[r * 4 + 3]);
  }
}

void CollapseEngine::classify_points() {
  const size_t np = point_count_;
  level_.assign(np, kLevelFree);
  border_.assign(np, 0);
  // Each point's class depends only on its own triangles: fixed blocks in parallel, each with its
  // own lists (reused for every point of the block).
  parallel_for_blocks(np, kPointBlock, [&](size_t block_begin, size_t block_end) {
    std::vector<uint32_t> nbr, uses, wedges, tris, stack, seen;
    for (size_t p = block_begin; p < block_end; ++p) {
      nbr.clear();
      uses.clear();
      wedges.clear();
      const uint32_t begin = adj_offset_[p], end = begin + adj_count_[p];
      for (uint32_t k = begin; k < end; ++k) {
        const uint32_t t = pool_[k];
        for (int c = 0; c < 3; ++c) {
          const uint32_t q = tri_p_[t * 3 + c];
          if (q == p) {
            const uint32_t wv = tri_w_[t * 3 + c];
            if (std::find(wedges.begin(), wedges.end(), wv) == wedges.end()) wedges.push_back(wv);
            continue;
          }
          auto it = std::find(nbr.begin(), nbr.end(), q);
          if (it == nbr.end()) {
            nbr.push_back(q);
            uses.push_back(1);
          } else {
            ++uses[size_t(it - nbr.begin())];
          }
        }
      }
      size_t border_edges = 0;
      bool non_manifold = false;
      for (uint32_t u : uses) {
        if (u == 1) ++border_edges;
        if (u > 2) non_manifold = true;
      }
      // A single fan: the triangles around p are connected through shared edges.
      bool single_fan = true;
      if (!non_manifold && end > begin) {
        tris.assign(pool_.begin() + begin, pool_.begin() + end);
        stack.assign(1, tris[0]);
        seen.assign(1, tris[0]);
        while (!stack.empty()) {
          const uint32_t t = stack.back();
          stack.pop_back();
          for (uint32_t o : tris) {
            if (std::find(seen.begin(), seen.end(), o) != seen.end()) continue;
            int shared = 0;
            for (int a = 0; a < 3; ++a)
              for (int b = 0; b < 3; ++b)
                if (tri_p_[t * 3 + a] == tri_p_[o * 3 + b] && tri_p_[t * 3 + a] != p) ++shared;
            if (shared > 0) {
              seen.push_back(o);
              stack.push_back(o);
            }
          }
        }
        single_fan = seen.size() == tris.size();
      }
      border_[p] = border_edges > 0;
      if (non_manifold || !single_fan || (border_edges != 0 && border_edges != 2) || wedges.size() > 2 || end == begin) {
        level_[p] = kLevelLocked;
      } else if (border_edges == 2 || wedges.size() == 2) {
        level_[p] = kLevelFeature;
      }
    }
  });
}

size_t CollapseEngine::locked_point_count() const {
  size_t n = 0;
  for (size_t p = 0; p < point_count_; ++p) n += level_[p] == kLevelLocked;
  return n;
}

void CollapseEngine::scan_edge(uint32_t u, uint32_t v, EdgeScan* out) const {
  out->count = 0;
  out->wedge_count = 0;
  out->many_wedges = false;
  // A free point has one wedge, which every edge triangle carries, and a locked one never moves:
  // neither needs its wedges listed (collapses only ever shrink a point's wedge set).
  const bool wedges = level_[u] == kLevelFeature;
  const uint32_t begin = adj_offset_[u], end = begin + adj_count_[u];
  for (uint32_t k = begin; k < end; ++k) {
    const uint32_t t = pool_[k];
    const uint32_t* tp = &tri_p_[size_t(t) * 3];
    if (tp[0] == v || tp[1] == v || tp[2] == v) {
      if (out->count < 3) out->tri[out->count] = t;
      ++out->count;
    }
    if (!wedges) continue;
    const int c = tp[0] == u ? 0 : tp[1] == u ? 1 : 2;
    const uint32_t w = tri_w_[size_t(t) * 3 + size_t(c)];
    bool seen = false;
    for (uint32_t i = 0; i < out->wedge_count; ++i) seen |= out->wedges[i] == w;
    if (seen) continue;
    if (out->wedge_count < EdgeScan::kMaxWedges)
      out->wedges[out->wedge_count++] = w;
    else
      out->many_wedges = true;
  }
}

// Half-edge u -> v: u's wedges must each map to exactly one of v's wedges through the
// triangles on the edge (seams and material boundaries then move along themselves only).
// `scan` is scan_edge(u, v).
bool CollapseEngine::can_move(uint32_t u, uint32_t v, bool border_edge, const EdgeScan& scan, WedgeMap* map) const {
  if (level_[u] == kLevelLocked) return false;
  if (border_[u] && !border_edge) return false;
  const int ne = int(scan.count);
  if (ne < 1 || ne > 2) return false;
  WedgeMap m;
  for (int i = 0; i < ne; ++i) {
    const uint32_t t = scan.tri[i];
    uint32_t wu = ~0u, wv = ~0u;
    for (int c = 0; c < 3; ++c) {
      if (tri_p_[t * 3 + c] == u) wu = tri_w_[t * 3 + c];
      if (tri_p_[t * 3 + c] == v) wv = tri_w_[t * 3 + c];
    }
    bool found = false;
    for (uint32_t k = 0; k < m.count; ++k) {
      if (m.from[k] == wu) {
        if (m.to[k] != wv) return false;  // one wedge of u would split over two wedges of v
        found = true;
      }
    }
    if (!found) {
      m.from[m.count] = wu;
      m.to[m.count] = wv;
      ++m.count;
    }
  }
  // Every wedge of u must be carried over by an edge triangle (at most two can be).
  if (scan.many_wedges) return false;
  for (uint32_t i = 0; i < scan.wedge_count; ++i) {
    bool found = false;
    for (uint32_t k = 0; k < m.count; ++k) found |= m.from[k] == scan.wedges[i];
    if (!found) return false;
  }
  if (map) *map = m;
  return true;
}

InfluenceSet CollapseEngine::blended(const Candidate& c) const {
  if (c.t >= 1.0) return infl_[c.keep];
  return blend_influences(infl_[c.remove], infl_[c.keep], c.t, s_.options.influence_cap);
}

double CollapseEngine::dsd_cost(uint32_t u, uint32_t v, const double w[3], double t) const {
  const size_t stride = s_.quadric_slices * kQuadricCoeffCount;
  const float* qu = &q_[size_t(u) * stride];
  const float* qv = &q_[size_t(v) * stride];
  // Each pose's quadric at the new point skinned into that pose.
  const InfluenceSet infl =
      t >= 1.0 ? infl_[v] : blend_influences(infl_[u], infl_[v], t, s_.options.influence_cap);
  double err = 0, weight = 0;
  for (size_t i = 0; i < s_.quadric_slices; ++i) {
    const Quadric q = sum_quadrics(qu + i * kQuadricCoeffCount, qv + i * kQuadricCoeffCount);
    double m[12];
    s_.dsd_poses->blend(i, infl.joint, infl.weight, infl.count, m);
    const double px = m[0] * w[0] + m[1] * w[1] + m[2] * w[2] + m[3];
    const double py = m[4] * w[0] + m[5] * w[1] + m[6] * w[2] + m[7];
    const double pz = m[8] * w[0] + m[9] * w[1] + m[10] * w[2] + m[11];
    const double rho = s_.dsd_poses->weights[i];
    err += rho * std::max(0.0, q.error(px, py, pz));
    weight += rho * q.w;
  }
  return err / std::max(weight, 1e-30);
}

void CollapseEngine::evaluate(Candidate& c, bool optimal) const {
  const uint32_t u = c.remove, v = c.keep;
  const double pu[3] = {x_[u], y_[u], z_[u]}, pv[3] = {x_[v], y_[v], z_[v]};
  auto t_of = [&](const double w[3]) {
    const double d1 = distance(pu, w), d2 = distance(pv, w);
    return d1 + d2 > 0 ? d1 / (d1 + d2) : 1.0;
  };
  // One pose-independent (or bind-pose) quadric: summed once, evaluated at every candidate.
  const bool single = s_.options.method != Method::kDsd || s_.quadric_slices == 1;
  Quadric sum;
  if (single) {
    const size_t stride = s_.quadric_slices * kQuadricCoeffCount;
    sum = sum_quadrics(&q_[size_t(u) * stride], &q_[size_t(v) * stride]);
  }
  auto cost = [&](const double w[3], double t) {
    return single ? std::max(0.0, sum.error(w[0], w[1], w[2])) / std::max(sum.w, 1e-30) : dsd_cost(u, v, w, t);
  };
  if (!optimal) {
    std::memcpy(c.pos, pv, sizeof(pv));
    c.t = 1.0;
    c.moves = false;
    c.cost = cost(c.pos, 1.0);
    return;
  }
  // Candidate positions: the quadric minimizer (when well conditioned and near the edge), both
  // endpoints and the midpoint; the cheapest wins.
  double cands[4][3];
  int n = 0;
  {
    const size_t stride = s_.quadric_slices * kQuadricCoeffCount;
    Quadric q;
    if (single) {
      q = sum;
    } else {
      // DSD: pull each pose's quadric back through the midpoint's skinning to solve.
      const InfluenceSet mid = blend_influences(infl_[u], infl_[v], 0.5, s_.options.influence_cap);
      for (size_t i = 0; i < s_.quadric_slices; ++i) {
        const Quadric qi =
            sum_quadrics(&q_[size_t(u) * stride + i * kQuadricCoeffCount], &q_[size_t(v) * stride + i * kQuadricCoeffCount]);
        double k[12];
        s_.dsd_poses->blend(i, mid.joint, mid.weight, mid.count, k);
        Affine3 m;
        for (int e = 0; e < 12; ++e) m.m[e / 4][e % 4] = k[e];
        q += qi.transformed(m).scaled(s_.dsd_poses->weights[i]);
      }
    }
    double w[3];
    const double edge = distance(pu, pv);
    const double mid[3] = {0.5 * (pu[0] + pv[0]), 0.5 * (pu[1] + pv[1]), 0.5 * (pu[2] + pv[2])};
    if (q.minimize(w, 1e-7) && distance(w, mid) <= 2.0 * edge) {
      std::memcpy(cands[n++], w, sizeof(w));
    }
    std::memcpy(cands[n++], pv, sizeof(pv));
    std::memcpy(cands[n++], pu, sizeof(pu));
    std::memcpy(cands[n++], mid, sizeof(mid));
  }
  // The interpolation parameter matters to the DSD cost (it blends the influences); the other
  // methods need it only for the winner.
  double best = HUGE_VAL;
  int chosen = -1;
  for (int i = 0; i < n; ++i) {
    const double t = single ? 1.0 : t_of(cands[i]);
    const double ci = cost(cands[i], t);
    if (ci < best) {
      best = ci;
      chosen = i;
    }
  }
  if (chosen >= 0) {
    std::memcpy(c.pos, cands[chosen], sizeof(c.pos));
    c.t = t_of(cands[chosen]);
  }
  c.cost = best;
  c.moves = !(c.pos[0] == pv[0] && c.pos[1] == pv[1] && c.pos[2] == pv[2]);
  if (!c.moves) c.t = 1.0;
}

int CollapseEngine::options_for_edge(uint32_t a, uint32_t b, Candidate* out) const {
  if (a == b || !alive_[a] || !alive_[b]) return 0;
  if (level_[a] == kLevelLocked && level_[b] == kLevelLocked) return 0;
  EdgeScan sa, sb;
  scan_edge(a, b, &sa);
  const int ne = int(sa.count);
  if (ne < 1 || ne > 2) return 0;
  const bool border_edge = ne == 1;
  const bool ab = can_move(a, b, border_edge, sa, nullptr);
  bool ba = false;
  if (level_[b] != kLevelLocked && !(border_[b] && !border_edge)) {  // else can_move(b, a) fails at once
    scan_edge(b, a, &sb);
    ba = can_move(b, a, border_edge, sb, nullptr);
  }
  int n = 0;
  const bool optimal = s_.options.placement == Placement::kOptimal;
  if (optimal && ab && ba && level_[a] == level_[b]) {
    Candidate c;
    c.remove = std::max(a, b);
    c.keep = std::min(a, b);
    evaluate(c, true);
    out[n++] = c;
    return n;
  }
  if (ab) {
    Candidate c;
    c.remove = a;
    c.keep = b;
    evaluate(c, false);
    out[n++] = c;
  }
  if (ba) {
    Candidate c;
    c.remove = b;
    c.keep = a;
    evaluate(c, false);
    out[n++] = c;
  }
  return n;
}

bool CollapseEngine::link_condition(uint32_t u, uint32_t v, const EdgeScan& scan) {
  if (mark_generation_ > 0xfffffff0u) {
    std::fill(mark_.begin(), mark_.end(), 0u);
    mark_generation_ = 0;
  }
  const uint32_t g1 = ++mark_generation_, g2 = ++mark_generation_;
  for (uint32_t k = adj_offset_[u], e = k + adj_count_[u]; k < e; ++k)
    for (int c = 0; c < 3; ++c) {
      const uint32_t q = tri_p_[pool_[k] * 3 + c];
      if (q != u) mark_[q] = g1;
    }
  int common = 0;
  for (uint32_t k = adj_offset_[v], e = k + adj_count_[v]; k < e; ++k)
    for (int c = 0; c < 3; ++c) {
      const uint32_t q = tri_p_[pool_[k] * 3 + c];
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
        const uint32_t q = tri_p_[et[i] * 3 + c];
        if (q != u && q != v) opp[i] = q;
      }
    auto has_face = [&](uint32_t p, uint32_t other) {
      for (uint32_t k = adj_offset_[p], e = k + adj_count_[p]; k < e; ++k) {
        const uint32_t* tp = &tri_p_[size_t(pool_[k]) * 3];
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
      const uint32_t t = pool_[k];
      const uint32_t* tp = &tri_p_[size_t(t) * 3];
      if (tp[0] == other || tp[1] == other || tp[2] == other) continue;  // vanishes
      double before[3][3], after[3][3];
      for (int i = 0; i < 3; ++i) {
        const uint32_t q = tp[i];
        before[i][0] = x_[q];
        before[i][1] = y_[q];
        before[i][2] = z_[q];
        for (int j = 0; j < 3; ++j) after[i][j] = q == p ? w[j] : before[i][j];
      }
      double n0[3], n1[3];
      cross(before[0], before[1], before[2], n0);
      cross(after[0], after[1], after[2], n1);
      const double l1 = dot3(n1, n1);
      if (!(l1 > 1e-24)) return false;  // degenerate in the reference pose
      if (dot3(n0, n1) <= 0.0) return false;  // turned by 90 degrees or more
      for (size_t k2 = 0; k2 < check_count_; ++k2) {
        double pb[3][3], pa[3][3];
        for (int i = 0; i < 3; ++i) {
          const float* src = &check_pos_[(size_t(tp[i]) * check_count_ + k2) * 3];
          for (int j = 0; j < 3; ++j) {
            pb[i][j] = src[j];
            pa[i][j] = tp[i] == p ? double(wp[k2 * 3 + j]) : pb[i][j];
          }
        }
        double m0[3], m1[3];
        cross(pb[0], pb[1], pb[2], m0);
        cross(pa[0], pa[1], pa[2], m1);
        const double l0 = dot3(m0, m0);
        if (!(l0 > 1e-24)) continue;  // already degenerate in this pose
        if (dot3(m0, m1) < 0.0) return false;  // flips in a sampled pose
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

bool CollapseEngine::edge_entry(uint32_t a, uint32_t b, EdgeEntry* out) const {
  Candidate opts[3];
  const int n = options_for_edge(a, b, opts);
  if (n == 0) return false;
  double best = opts[0].cost;
  for (int i = 1; i < n; ++i) best = std::min(best, opts[i].cost);
  const uint32_t lo = std::min(a, b), hi = std::max(a, b);
  *out = {float(best), lo, hi, stamp_[lo] + stamp_[hi]};
  return true;
}

void CollapseEngine::push_edge(uint32_t a, uint32_t b) {
  EdgeEntry e;
  if (edge_entry(a, b, &e)) heap_.push(e);
}

void CollapseEngine::build_heap() {
  heap_.clear();
  std::vector<uint64_t> edges;
  edges.reserve(alive_triangle_count_ * 3);
  for (size_t t = 0; t < tri_alive_.size(); ++t) {
    if (!tri_alive_[t]) continue;
    for (int c = 0; c < 3; ++c) {
      const uint32_t a = tri_p_[t * 3 + c], b = tri_p_[t * 3 + (c + 1) % 3];
      edges.push_back((uint64_t(std::min(a, b)) << 32) | std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  // Every edge evaluated in parallel (the evaluation only reads), then queued in edge order.
  std::vector<EdgeEntry> entries(edges.size());
  std::vector<uint8_t> has(edges.size(), 0);
  parallel_for_blocks(edges.size(), kFaceBlock, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i)
      has[i] = edge_entry(uint32_t(edges[i] >> 32), uint32_t(edges[i] & 0xffffffffu), &entries[i]);
  });
  heap_.reserve(edges.size() * 2);
  for (size_t i = 0; i < edges.size(); ++i)
    if (has[i]) heap_.append(entries[i]);
  heap_.heapify();
}

void CollapseEngine::adjacency_push(uint32_t p, uint32_t t) {
  if (adj_count_[p] == adj_capacity_[p]) {
    const uint32_t capacity = adj_capacity_[p] * 2 + 4;
    const uint32_t offset = uint32_t(pool_.size());
    pool_.resize(pool_.size() + capacity);
    std::copy(pool_.begin() + adj_offset_[p], pool_.begin() + adj_offset_[p] + adj_count_[p], pool_.begin() + offset);
    adj_offset_[p] = offset;
    adj_capacity_[p] = capacity;
  }
  pool_[adj_offset_[p] + adj_count_[p]++] = t;
}

void CollapseEngine::adjacency_remove(uint32_t p, uint32_t t) {
  uint32_t* list = &pool_[adj_offset_[p]];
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
      if (tri_p_[size_t(pool_[k]) * 3 + size_t(c)] == p) out->push_back(tri_w_[size_t(pool_[k]) * 3 + size_t(c)]);
  std::sort(out->begin(), out->end());
  out->erase(std::unique(out->begin(), out->end()), out->end());
}

void CollapseEngine::apply(const Candidate& c, const WedgeMap& map) {
  const uint32_t u = c.remove, v = c.keep;
  const InfluenceSet infl = blended(c);
  CollapseLog* log = s_.log;
  const uint32_t stride = float_stride_, slots = s_.mesh->influence_count;
  // For the log: every wedge the collapse can remove or change, with its data before.
  ApplyScratch& sc = scratch_;
  std::vector<uint32_t>& touched = sc.touched;
  std::vector<float>& before_floats = sc.before_floats;
  std::vector<uint16_t>& before_joints = sc.before_joints;
  std::vector<float>& before_weights = sc.before_weights;
  touched.clear();
  if (log) {
    for (uint32_t i = 0; i < map.count; ++i) touched.push_back(map.from[i]);
    std::vector<uint32_t>& kept = sc.kept;
    wedges_of(v, &kept);
    touched.insert(touched.end(), kept.begin(), kept.end());
    for (uint32_t k = adj_offset_[u], e = k + adj_count_[u]; k < e; ++k) {
      const uint32_t* tp = &tri_p_[size_t(pool_[k]) * 3];
      if (tp[0] == v || tp[1] == v || tp[2] == v)
        touched.insert(touched.end(), &tri_w_[size_t(pool_[k]) * 3], &tri_w_[size_t(pool_[k]) * 3] + 3);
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
    infl_[v] = infl;
    moved_[v] = 1;
  }
  if (c.moves) {
    x_[v] = c.pos[0];
    y_[v] = c.pos[1];
    z_[v] = c.pos[2];
    moved_[v] = 1;
  }
  if ((c.moves || c.t < 1.0) && check_count_ > 0) skin_check(infl, c.pos, &check_pos_[size_t(v) * check_count_ * 3]);

  const size_t q_stride = s_.quadric_slices * kQuadricCoeffCount;
  for (size_t k = 0; k < q_stride; ++k) q_[size_t(v) * q_stride + k] += q_[size_t(u) * q_stride + k];

  // Triangles around u: the two on the edge vanish, the rest move to v with mapped wedges.
  std::vector<uint32_t>& list = sc.list;
  list.assign(pool_.begin() + adj_offset_[u], pool_.begin() + adj_offset_[u] + adj_count_[u]);
  for (uint32_t t : list) {
    uint32_t* tp = &tri_p_[size_t(t) * 3];
    uint32_t* tw = &tri_w_[size_t(t) * 3];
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
  alive_[u] = 0;
  ++stamp_[u];
  ++stamp_[v];
  const double error = std::sqrt(c.cost) * s_.scale;
  max_error_ = std::max(max_error_, error);
  records_.push_back({u, v, float(error)});
  if (log) {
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
      const uint32_t wedge = touched[i], point = s_.welded->point_of_vertex[wedge];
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
}

void CollapseEngine::run(ProgressFn progress, void* progress_user) {
  const size_t target = s_.options.target_triangle_count;
  const double max_cost =
      std::isfinite(s_.options.max_error) ? (s_.options.max_error / s_.scale) * (s_.options.max_error / s_.scale) : HUGE_VAL;
  const size_t start = alive_triangle_count_;
  const size_t span = start > target ? start - target : 1;
  size_t next_report = 0;
  bool stopped_by_error = false;
  size_t collapses_since_build = 1, sweeps = 0;
  std::vector<uint32_t> nbr;
  // Bounded work: every pop removes an entry, every push follows a performed collapse (at most one
  // per edge around the kept point) or a failed option (at most one per pop), and a new sweep over
  // all edges needs a collapse since the last one and happens at most kMaxSweeps times.
  while (alive_triangle_count_ > target && !stopped_by_error) {
    if (heap_.empty()) {
      if (collapses_since_build == 0 || sweeps == kMaxSweeps) break;  // nothing valid left (or given up)
      ++sweeps;
      collapses_since_build = 0;
      build_heap();
      if (heap_.empty()) break;
    }
    const EdgeEntry e = heap_.pop();
    if (!alive_[e.a] || !alive_[e.b] || stamp_[e.a] + stamp_[e.b] != e.stamp) continue;

    Candidate opts[3];
    const int n = options_for_edge(e.a, e.b, opts);
    for (int i = 1; i < n; ++i)  // order by (cost, removed point); n <= 2
      for (int k = i; k > 0 && (opts[k].cost < opts[k - 1].cost ||
                                (opts[k].cost == opts[k - 1].cost && opts[k].remove < opts[k - 1].remove));
           --k)
        std::swap(opts[k], opts[k - 1]);
    int chosen = -1;
    WedgeMap map;
    for (int i = 0; i < n; ++i) {
      if (valid(opts[i], &map)) {
        chosen = i;
        break;
      }
    }
    if (chosen < 0) continue;
    const Candidate& c = opts[chosen];
    if (float(c.cost) > e.cost) {  // the cheaper option became invalid: requeue at the real cost
      heap_.push({float(c.cost), e.a, e.b, e.stamp});
      continue;
    }
    if (c.cost > max_cost) {
      stopped_by_error = true;
      break;
    }
    apply(c, map);
    ++collapses_since_build;

    // Requeue every edge around the kept point.
    const uint32_t v = c.keep;
    nbr.clear();
    for (uint32_t k = adj_offset_[v], end = k + adj_count_[v]; k < end; ++k)
      for (int j = 0; j < 3; ++j) {
        const uint32_t q = tri_p_[pool_[k] * 3 + j];
        if (q != v) nbr.push_back(q);
      }
    std::sort(nbr.begin(), nbr.end());
    nbr.erase(std::unique(nbr.begin(), nbr.end()), nbr.end());
    for (uint32_t q : nbr) push_edge(v, q);
    // Lazy invalidation leaves stale entries behind (every edge of both points, per collapse):
    // when they outnumber the live edges, drop them in one linear pass rather than one pop each.
    if (heap_.size() > 4 * alive_triangle_count_ + 64)
      heap_.filter([&](const EdgeEntry& x) { return alive_[x.a] && alive_[x.b] && stamp_[x.a] + stamp_[x.b] == x.stamp; });

    if (progress) {
      const size_t done = start - alive_triangle_count_;
      if (done >= next_report) {
        progress(progress_user, "collapse", std::min(1.0, double(done) / double(span)));
        next_report = done + span / 100 + 1;
      }
    }
  }
  if (progress) progress(progress_user, "collapse", 1.0);
}

void CollapseEngine::output_vertex(uint32_t v, float* floats, uint16_t* joints, float* weights) const {
  const SkinnedMesh& in = *s_.mesh;
  const uint32_t p = s_.welded->point_of_vertex[v];
  if (moved_[p]) {
    floats[0] = float(x_[p] * s_.scale + s_.center[0]);
    floats[1] = float(y_[p] * s_.scale + s_.center[1]);
    floats[2] = float(z_[p] * s_.scale + s_.center[2]);
  } else {
    floats[0] = in.x[v];
    floats[1] = in.y[v];
    floats[2] = in.z[v];
  }
  uint32_t offset = 3;
  for (const VertexAttribute& a : attributes_) {
    std::copy_n(&a.values[size_t(v) * a.component_count], a.component_count, floats + offset);
    offset += a.component_count;
  }
  if (in.influence_count == 0) return;
  const uint32_t cap = std::min<uint32_t>(s_.options.influence_cap, slot_count_);
  InfluenceSet set;
  if (moved_[p]) {
    set = infl_[p];
  } else {
    set.count = in.influence_count;
    for (uint32_t s = 0; s < in.influence_count; ++s) {
      set.joint[s] = in.joints[s][v];
      set.weight[s] = in.weights[s][v];
    }
  }
  uint32_t nonzero = 0;
  for (uint32_t s = 0; s < set.count; ++s) nonzero += set.weight[s] > 0;
  if (nonzero > cap || moved_[p]) set = normalize_influences(set, cap);
  for (uint32_t s = 0; s < in.influence_count; ++s) {
    joints[s] = s < set.count && set.weight[s] > 0 ? set.joint[s] : 0;
    weights[s] = s < set.count ? set.weight[s] : 0.0f;
  }
}

void CollapseEngine::finish_log() const {
  CollapseLog* log = s_.log;
  if (!log) return;
  const uint32_t stride = float_stride_, slots = s_.mesh->influence_count;
  std::vector<uint8_t> used(s_.mesh->vertex_count(), 0);
  for (size_t t = 0; t < tri_alive_.size(); ++t) {
    if (!tri_alive_[t]) continue;
    log->base_triangle.push_back(uint32_t(t));
    for (int k = 0; k < 3; ++k) {
      log->base_corners.push_back(tri_w_[t * 3 + size_t(k)]);
      used[tri_w_[t * 3 + size_t(k)]] = 1;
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

void CollapseEngine::write_mesh(SkinnedMesh* out) const {
  const SkinnedMesh& in = *s_.mesh;
  const WeldedMesh& w = *s_.welded;
  std::vector<uint32_t> remap(in.vertex_count(), ~0u);
  std::vector<uint32_t> order;
  for (size_t t = 0; t < tri_alive_.size(); ++t) {
    if (!tri_alive_[t]) continue;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = tri_w_[t * 3 + k];
      if (remap[v] == ~0u) {
        remap[v] = 0;
        order.push_back(v);
      }
    }
  }
  std::sort(order.begin(), order.end());  // keep the input's vertex order
  for (size_t i = 0; i < order.size(); ++i) remap[order[i]] = uint32_t(i);
  const size_t nv = order.size();
  const uint32_t stride = float_stride_, slots = in.influence_count;

  SkinnedMesh m;
  m.x.resize(nv);
  m.y.resize(nv);
  m.z.resize(nv);
  m.influence_count = in.influence_count;
  m.joint_count = in.joint_count;
  for (uint32_t s = 0; s < slots; ++s) {
    m.joints[s].assign(nv, 0);
    m.weights[s].assign(nv, 0.0f);
  }
  m.attributes.resize(attributes_.size());
  for (size_t a = 0; a < attributes_.size(); ++a) {
    m.attributes[a].name = attributes_[a].name;
    m.attributes[a].kind = attributes_[a].kind;
    m.attributes[a].component_count = attributes_[a].component_count;
    m.attributes[a].values.resize(nv * attributes_[a].component_count);
  }
  std::vector<float> floats(stride);
  uint16_t joints[kMaxInfluences];
  float weights[kMaxInfluences];
  for (size_t i = 0; i < nv; ++i) {
    output_vertex(order[i], floats.data(), joints, weights);
    m.x[i] = floats[0];
    m.y[i] = floats[1];
    m.z[i] = floats[2];
    uint32_t offset = 3;
    for (VertexAttribute& a : m.attributes) {
      std::copy_n(floats.begin() + offset, a.component_count, a.values.begin() + long(i * a.component_count));
      offset += a.component_count;
    }
    for (uint32_t s = 0; s < slots; ++s) {
      m.joints[s][i] = joints[s];
      m.weights[s][i] = weights[s];
    }
  }
  for (size_t t = 0; t < tri_alive_.size(); ++t) {
    if (!tri_alive_[t]) continue;
    for (int k = 0; k < 3; ++k) m.indices.push_back(remap[tri_w_[t * 3 + k]]);
    m.materials.push_back(in.materials[w.triangle_source[t]]);
  }
  *out = std::move(m);
}

}  // namespace internal
}  // namespace poselod
