// SPDX-License-Identifier: MIT
// The options of an edge: which end may go (point classes, borders, wedge mapping), where the kept
// point goes (optimal placement or an endpoint) and what it costs (one quadric, or each pose's
// quadric at the new point skinned into that pose for dsd).
#include "internal/collapse_engine.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "internal/collapse_math.h"
#include "internal/dsd_lanes.h"

namespace poselod {
namespace internal {

void CollapseEngine::scan_edge(uint32_t u, uint32_t v, EdgeScan* out) const {
  out->count = 0;
  out->wedge_count = 0;
  out->many_wedges = false;
  // A free point has one wedge, which every edge triangle carries, and a locked one never moves:
  // neither needs its wedges listed (collapses only ever shrink a point's wedge set).
  const bool wedges = rule_of(point_class_[u]).lists_wedges;
  const uint32_t begin = adj_offset_[u], end = begin + adj_count_[u];
  for (uint32_t k = begin; k < end; ++k) {
    const uint32_t t = adjacency_[k];
    const uint32_t* tp = &tri_points_[size_t(t) * 3];
    if (tp[0] == v || tp[1] == v || tp[2] == v) {
      if (out->count < 3) out->tri[out->count] = t;
      ++out->count;
    }
    if (!wedges) continue;
    const int c = tp[0] == u ? 0 : tp[1] == u ? 1 : 2;
    const uint32_t w = tri_wedges_[size_t(t) * 3 + size_t(c)];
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
  if (!rule_of(point_class_[u]).may_move) return false;
  if (on_border_[u] && !border_edge) return false;
  const int ne = int(scan.count);
  if (ne < 1 || ne > 2) return false;
  WedgeMap m;
  for (int i = 0; i < ne; ++i) {
    const uint32_t t = scan.tri[i];
    uint32_t wu = ~0u, wv = ~0u;
    for (int c = 0; c < 3; ++c) {
      if (tri_points_[t * 3 + c] == u) wu = tri_wedges_[t * 3 + c];
      if (tri_points_[t * 3 + c] == v) wv = tri_wedges_[t * 3 + c];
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
  if (c.t >= 1.0) return influences_[c.keep];
  return blend_influences(influences_[c.remove], influences_[c.keep], c.t, setup_.options.influence_cap);
}

double CollapseEngine::dsd_cost(uint32_t u, uint32_t v, const double w[3], double t) const {
  const size_t S = setup_.quadric_slices;
  const float* qu = &quadrics_[size_t(u) * kQuadricCoeffCount * S];
  const float* qv = &quadrics_[size_t(v) * kQuadricCoeffCount * S];
  // Each pose's quadric at the new point skinned into that pose.
  const InfluenceSet infl =
      t >= 1.0 ? influences_[v] : blend_influences(influences_[u], influences_[v], t, setup_.options.influence_cap);
  // The power mean over poses (SimplifyOptions::pose_norm): weights rho_i * w_i, values e_i / w_i.
  // p = 1 sums the errors directly (the mean needs no division per pose).
  const double p = double(setup_.options.pose_norm);
  const double* rho = setup_.dsd_poses->weights.data();
  double err = 0, weight = 0;
  for (size_t p0 = 0; p0 < S; p0 += kPoseLanes) {
    const size_t n = std::min(kPoseLanes, S - p0);
    double m[12][kPoseLanes];
    lanes_->blend(pose_matrices_.data(), S, infl, p0, n, m);
    double e[kPoseLanes], qw[kPoseLanes];
    lanes_->errors(m, w, qu, qv, S, p0, n, e, qw);
    for (size_t l = 0; l < n; ++l) {
      const double r = rho[p0 + l];
      if (p == 1.0) {
        err += r * e[l];
      } else if (qw[l] > 0) {
        const double mean_sq = e[l] / qw[l];
        err += r * qw[l] * (p == 2.0 ? mean_sq * mean_sq : std::pow(mean_sq, p));
      }
      weight += r * qw[l];
    }
  }
  const double mean = err / std::max(weight, 1e-30);
  if (p == 1.0) return mean;
  return p == 2.0 ? std::sqrt(mean) : std::pow(mean, 1.0 / p);
}

void CollapseEngine::evaluate(Candidate& c, bool optimal) const {
  const uint32_t u = c.remove, v = c.keep;
  const double pu[3] = {x_[u], y_[u], z_[u]}, pv[3] = {x_[v], y_[v], z_[v]};
  auto t_of = [&](const double w[3]) {
    const double d1 = distance(pu, w), d2 = distance(pv, w);
    return d1 + d2 > 0 ? d1 / (d1 + d2) : 1.0;
  };
  // One pose-independent (or bind-pose) quadric: summed once, evaluated at every candidate.
  const bool single = setup_.options.method != Method::kDsd || setup_.quadric_slices == 1;
  const size_t S = setup_.quadric_slices;
  Quadric sum;
  if (single) sum = sum_quadrics(&quadrics_[size_t(u) * kQuadricCoeffCount], &quadrics_[size_t(v) * kQuadricCoeffCount]);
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
    Quadric q;
    if (single) {
      q = sum;
    } else {
      // DSD: pull each pose's quadric back through the midpoint's skinning to solve.
      const InfluenceSet mid = blend_influences(influences_[u], influences_[v], 0.5, setup_.options.influence_cap);
      const float* qu = &quadrics_[size_t(u) * kQuadricCoeffCount * S];
      const float* qv = &quadrics_[size_t(v) * kQuadricCoeffCount * S];
      for (size_t p0 = 0; p0 < S; p0 += kPoseLanes) {
        const size_t lanes = std::min(kPoseLanes, S - p0);
        double k[12][kPoseLanes];
        lanes_->blend(pose_matrices_.data(), S, mid, p0, lanes, k);
        double pulled[kQuadricCoeffCount][kPoseLanes];
        lanes_->pulled_back(qu, qv, S, p0, lanes, k, setup_.dsd_poses->weights.data(), pulled);
        for (size_t l = 0; l < lanes; ++l) {
          q.a00 += pulled[kA00][l], q.a11 += pulled[kA11][l], q.a22 += pulled[kA22][l];
          q.a01 += pulled[kA01][l], q.a02 += pulled[kA02][l], q.a12 += pulled[kA12][l];
          q.b0 += pulled[kB0][l], q.b1 += pulled[kB1][l], q.b2 += pulled[kB2][l];
          q.c += pulled[kC][l], q.w += pulled[kW][l];
        }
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
  if (a == b || !point_alive_[a] || !point_alive_[b]) return 0;
  if (!rule_of(point_class_[a]).may_move && !rule_of(point_class_[b]).may_move) return 0;
  EdgeScan sa, sb;
  scan_edge(a, b, &sa);
  const int ne = int(sa.count);
  if (ne < 1 || ne > 2) return 0;
  const bool border_edge = ne == 1;
  const bool ab = can_move(a, b, border_edge, sa, nullptr);
  bool ba = false;
  if (rule_of(point_class_[b]).may_move && !(on_border_[b] && !border_edge)) {  // else can_move(b, a) fails at once
    scan_edge(b, a, &sb);
    ba = can_move(b, a, border_edge, sb, nullptr);
  }
  int n = 0;
  const bool optimal = setup_.options.placement == Placement::kOptimal;
  if (optimal && ab && ba && point_class_[a] == point_class_[b]) {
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

}  // namespace internal
}  // namespace poselod
