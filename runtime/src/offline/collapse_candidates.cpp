// SPDX-License-Identifier: MIT
// The options of an edge: which end may go (point classes, borders, wedge mapping), where the kept
// point goes (optimal placement or an endpoint) and what it costs (one quadric, or each pose's
// quadric at the new point skinned into that pose for dsd).
#include "internal/collapse_engine.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "internal/collapse_math.h"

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

namespace {

// Poses per block of the per-pose loops: each block's lanes are computed side by side (loops the
// compiler vectorizes), then folded into the sums in pose order, so the result is the same as one
// pose at a time.
constexpr size_t kPoseLanes = 16;

// The blended skinning matrices of `infl` for poses [p0, p0 + n): out[e][lane], the same sums in
// the same order as SkinningPoses::blend (joint by joint from zero, in double).
void blend_lanes(const std::vector<double>& lanes, size_t pose_count, const InfluenceSet& infl, size_t p0, size_t n,
                 double out[12][kPoseLanes]) {
  if (infl.count == 0) {
    for (int e = 0; e < 12; ++e)
      for (size_t l = 0; l < n; ++l) out[e][l] = 0;
    return;
  }
  for (uint32_t i = 0; i < infl.count; ++i) {
    const double w = double(infl.weight[i]);
    const double* k = &lanes[size_t(infl.joint[i]) * 12 * pose_count + p0];
    for (int e = 0; e < 12; ++e) {
      const double* ke = k + size_t(e) * pose_count;
      if (i == 0) {
        for (size_t l = 0; l < n; ++l) out[e][l] = 0.0 + w * ke[l];  // as from a zeroed sum
      } else {
        for (size_t l = 0; l < n; ++l) out[e][l] += w * ke[l];
      }
    }
  }
}

// Quadric::transformed(M).scaled(rho) for each lane's quadric (the sum of the float slices `qa`
// and `qb` at lanes [p0, p0 + n), stride `pose_count` per coefficient) and skinning matrix m,
// term for term as those functions compute it; out[coefficient][lane].
void pulled_back_lanes(const float* qa, const float* qb, size_t pose_count, size_t p0, size_t n,
                       const double m[12][kPoseLanes], const double* rho, double out[kQuadricCoeffCount][kPoseLanes]) {
  for (size_t l = 0; l < n; ++l) {
    auto q = [&](unsigned c) { return double(qa[c * pose_count + p0 + l]) + qb[c * pose_count + p0 + l]; };
    const double a00 = q(kA00), a11 = q(kA11), a22 = q(kA22), a01 = q(kA01), a02 = q(kA02), a12 = q(kA12);
    const double b0 = q(kB0), b1 = q(kB1), b2 = q(kB2), c = q(kC), w = q(kW);
    const double r00 = m[0][l], r01 = m[1][l], r02 = m[2][l], t0 = m[3][l];
    const double r10 = m[4][l], r11 = m[5][l], r12 = m[6][l], t1 = m[7][l];
    const double r20 = m[8][l], r21 = m[9][l], r22 = m[10][l], t2 = m[11][l];
    // AR = A R
    const double ar00 = a00 * r00 + a01 * r10 + a02 * r20, ar01 = a00 * r01 + a01 * r11 + a02 * r21,
                 ar02 = a00 * r02 + a01 * r12 + a02 * r22;
    const double ar10 = a01 * r00 + a11 * r10 + a12 * r20, ar11 = a01 * r01 + a11 * r11 + a12 * r21,
                 ar12 = a01 * r02 + a11 * r12 + a12 * r22;
    const double ar20 = a02 * r00 + a12 * r10 + a22 * r20, ar21 = a02 * r01 + a12 * r11 + a22 * r21,
                 ar22 = a02 * r02 + a12 * r12 + a22 * r22;
    // R^T A R (the six unique entries)
    const double n00 = r00 * ar00 + r10 * ar10 + r20 * ar20, n11 = r01 * ar01 + r11 * ar11 + r21 * ar21,
                 n22 = r02 * ar02 + r12 * ar12 + r22 * ar22;
    const double n01 = r00 * ar01 + r10 * ar11 + r20 * ar21, n02 = r00 * ar02 + r10 * ar12 + r20 * ar22,
                 n12 = r01 * ar02 + r11 * ar12 + r21 * ar22;
    // A t + b
    const double atb0 = a00 * t0 + a01 * t1 + a02 * t2 + b0, atb1 = a01 * t0 + a11 * t1 + a12 * t2 + b1,
                 atb2 = a02 * t0 + a12 * t1 + a22 * t2 + b2;
    const double nb0 = r00 * atb0 + r10 * atb1 + r20 * atb2, nb1 = r01 * atb0 + r11 * atb1 + r21 * atb2,
                 nb2 = r02 * atb0 + r12 * atb1 + r22 * atb2;
    const double tat = t0 * (atb0 - b0) + t1 * (atb1 - b1) + t2 * (atb2 - b2);
    const double nc = tat + 2.0 * (b0 * t0 + b1 * t1 + b2 * t2) + c;
    const double s = rho[p0 + l];
    out[kA00][l] = n00 * s, out[kA11][l] = n11 * s, out[kA22][l] = n22 * s;
    out[kA01][l] = n01 * s, out[kA02][l] = n02 * s, out[kA12][l] = n12 * s;
    out[kB0][l] = nb0 * s, out[kB1][l] = nb1 * s, out[kB2][l] = nb2 * s;
    out[kC][l] = nc * s, out[kW][l] = w * s;
  }
}

}  // namespace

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
    blend_lanes(dsd_lanes_, S, infl, p0, n, m);
    double e[kPoseLanes], qw[kPoseLanes];
    auto q = [&](unsigned c, size_t l) { return double(qu[c * S + p0 + l]) + qv[c * S + p0 + l]; };
    for (size_t l = 0; l < n; ++l) {
      const double x = m[0][l] * w[0] + m[1][l] * w[1] + m[2][l] * w[2] + m[3][l];
      const double y = m[4][l] * w[0] + m[5][l] * w[1] + m[6][l] * w[2] + m[7][l];
      const double z = m[8][l] * w[0] + m[9][l] * w[1] + m[10][l] * w[2] + m[11][l];
      // Quadric::error, term for term.
      const double ax = q(kA00, l) * x + q(kA01, l) * y + q(kA02, l) * z;
      const double ay = q(kA01, l) * x + q(kA11, l) * y + q(kA12, l) * z;
      const double az = q(kA02, l) * x + q(kA12, l) * y + q(kA22, l) * z;
      const double ql = x * ax + y * ay + z * az + 2.0 * (q(kB0, l) * x + q(kB1, l) * y + q(kB2, l) * z) + q(kC, l);
      e[l] = 0.0 < ql ? ql : 0.0;  // std::max(0.0, ql)
      qw[l] = q(kW, l);
    }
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
        blend_lanes(dsd_lanes_, S, mid, p0, lanes, k);
        double pulled[kQuadricCoeffCount][kPoseLanes];
        pulled_back_lanes(qu, qv, S, p0, lanes, k, setup_.dsd_poses->weights.data(), pulled);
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
