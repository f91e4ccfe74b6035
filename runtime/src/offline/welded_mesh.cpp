// SPDX-License-Identifier: MIT
#include "poselod/offline/welded_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "poselod/base/simd.h"

namespace poselod {
namespace {

// Key of a render vertex for welding: position bits and the sorted non-zero influences.
struct WeldKey {
  uint32_t bits[4 + 2 * kMaxInfluences];  // position, influences, the side of a two-sided sheet
  uint32_t size;
  bool operator==(const WeldKey& o) const {
    return size == o.size && std::memcmp(bits, o.bits, size * sizeof(uint32_t)) == 0;
  }
};

struct WeldKeyHash {
  size_t operator()(const WeldKey& k) const {
    uint64_t h = 1469598103934665603ull;
    for (uint32_t i = 0; i < k.size; ++i) h = (h ^ k.bits[i]) * 1099511628211ull;
    return size_t(h ^ (h >> 29));
  }
};

struct VectorHash {
  size_t operator()(const std::vector<uint32_t>& k) const {
    uint64_t h = 1469598103934665603ull;
    for (uint32_t x : k) h = (h ^ x) * 1099511628211ull;
    return size_t(h ^ (h >> 29));
  }
};

uint32_t float_bits(float f) {
  if (f == 0.0f) f = 0.0f;  // +0 and -0 weld
  uint32_t u;
  std::memcpy(&u, &f, sizeof(u));
  return u;
}

WeldKey make_key(const SkinnedMesh& mesh, size_t v) {
  WeldKey key{};
  key.bits[0] = float_bits(mesh.x[v]);
  key.bits[1] = float_bits(mesh.y[v]);
  key.bits[2] = float_bits(mesh.z[v]);
  key.size = 3;
  // Influences in a canonical order (by joint), zero weights dropped.
  std::pair<uint16_t, float> infl[kMaxInfluences];
  uint32_t n = 0;
  for (uint32_t s = 0; s < mesh.influence_count; ++s)
    if (mesh.weights[s][v] > 0) infl[n++] = {mesh.joints[s][v], mesh.weights[s][v]};
  for (uint32_t i = 1; i < n; ++i)  // insertion sort by joint (n <= 8)
    for (uint32_t k = i; k > 0 && infl[k - 1].first > infl[k].first; --k) std::swap(infl[k - 1], infl[k]);
  for (uint32_t i = 0; i < n; ++i) {
    key.bits[key.size++] = infl[i].first;
    key.bits[key.size++] = float_bits(infl[i].second);
  }
  return key;
}

// CSR from items of `arity` points each: for every point, the items that use it, ascending.
void build_csr(const std::vector<uint32_t>& items, size_t arity, size_t point_count, std::vector<uint32_t>* offsets,
               std::vector<uint32_t>* list) {
  offsets->assign(point_count + 1, 0);
  for (uint32_t p : items) ++(*offsets)[p + 1];
  for (size_t p = 0; p < point_count; ++p) (*offsets)[p + 1] += (*offsets)[p];
  list->resize(items.size());
  std::vector<uint32_t> fill(offsets->begin(), offsets->end() - 1);
  for (size_t i = 0; i < items.size(); ++i) (*list)[fill[items[i]]++] = uint32_t(i / arity);
}

// Render vertices with the same key (position bits, influences and, when `side` is given, the
// vertex's side) are one point: point ids in order of first appearance.
void weld_by_key(const SkinnedMesh& mesh, const std::vector<uint8_t>* side, std::vector<uint32_t>* point_of_vertex,
                 std::vector<uint32_t>* representative) {
  const size_t n = mesh.vertex_count();
  point_of_vertex->assign(n, 0);
  representative->clear();
  std::unordered_map<WeldKey, uint32_t, WeldKeyHash> map;
  map.reserve(n);
  for (size_t v = 0; v < n; ++v) {
    WeldKey key = make_key(mesh, v);
    if (side) key.bits[key.size++] = (*side)[v];
    auto it = map.emplace(key, uint32_t(representative->size()));
    if (it.second) representative->push_back(uint32_t(v));
    (*point_of_vertex)[v] = it.first->second;
  }
}

// Two-sided sheets: a triangle whose points are another's in reverse order is its back. Pairs
// are made in triangle order (of the triangles over one set of three points, those oriented as
// the first are fronts, the others backs, paired in order); a render vertex is on the back side
// when every triangle that uses it is a back. Empty when the mesh has no such pair. Triangles are
// compared only with those sharing their lowest point (build_csr's lists, 8 bytes per triangle).
std::vector<uint8_t> back_side_vertices(const SkinnedMesh& mesh, const std::vector<uint32_t>& point,
                                        size_t point_count) {
  const size_t nt = mesh.triangle_count();
  struct Corner {
    std::array<uint32_t, 3> sorted;
    uint8_t odd;  // orientation against the sorted order
  };
  const auto corners = [&](size_t t, Corner* c) {
    std::array<uint32_t, 3> k = {point[mesh.indices[t * 3]], point[mesh.indices[t * 3 + 1]],
                                 point[mesh.indices[t * 3 + 2]]};
    if (k[0] == k[1] || k[1] == k[2] || k[0] == k[2]) return false;
    uint8_t odd = 0;
    if (k[0] > k[1]) std::swap(k[0], k[1]), odd ^= 1;
    if (k[1] > k[2]) std::swap(k[1], k[2]), odd ^= 1;
    if (k[0] > k[1]) std::swap(k[0], k[1]), odd ^= 1;
    *c = {k, odd};
    return true;
  };
  // Each triangle listed under its lowest point (a degenerate one too; it is skipped below).
  std::vector<uint32_t> lowest(nt), offsets, items;
  for (size_t t = 0; t < nt; ++t)
    lowest[t] = std::min({point[mesh.indices[t * 3]], point[mesh.indices[t * 3 + 1]], point[mesh.indices[t * 3 + 2]]});
  build_csr(lowest, 1, point_count, &offsets, &items);
  Corner c{};
  std::vector<uint8_t> back(nt, 0);
  bool any = false;
  std::vector<std::pair<Corner, uint32_t>> list;  // reused: one point's triangles
  std::vector<uint32_t> front, other;
  for (size_t p = 0; p < point_count; ++p) {
    if (offsets[p + 1] - offsets[p] < 2) continue;
    list.clear();
    for (uint32_t k = offsets[p]; k < offsets[p + 1]; ++k) {
      if (!corners(items[k], &c)) continue;
      // Insertion by the sorted points, after equal ones: stable (triangle order within a group).
      size_t at = list.size();
      list.push_back({c, items[k]});
      for (; at > 0 && c.sorted < list[at - 1].first.sorted; --at) list[at] = list[at - 1];
      list[at] = {c, items[k]};
    }
    for (size_t g = 0; g < list.size();) {
      size_t e = g + 1;
      while (e < list.size() && list[e].first.sorted == list[g].first.sorted) ++e;
      if (e - g > 1) {  // one set of three points: fronts oriented as the first, the others backs
        front.clear();
        other.clear();
        for (size_t k = g; k < e; ++k) (list[k].first.odd == list[g].first.odd ? front : other).push_back(list[k].second);
        for (size_t k = 0; k < std::min(front.size(), other.size()); ++k) back[other[k]] = 1, any = true;
      }
      g = e;
    }
  }
  if (!any) return {};
  std::vector<uint32_t> uses(mesh.vertex_count(), 0), back_uses(mesh.vertex_count(), 0);
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh.indices[t * 3 + size_t(k)];
      ++uses[v];
      back_uses[v] += back[t];
    }
  std::vector<uint8_t> side(mesh.vertex_count(), 0);
  for (size_t v = 0; v < side.size(); ++v) side[v] = uses[v] > 0 && back_uses[v] == uses[v];
  return side;
}

// Points: render vertices with the same position bits and influences are one, except that the
// back of a two-sided sheet gets points of its own, so each side is a sheet with open borders
// (rather than every edge shared by a triangle facing each way, which no collapse may touch).
void weld_points(const SkinnedMesh& mesh, WeldedMesh* w) {
  weld_by_key(mesh, nullptr, &w->point_of_vertex, &w->representative);
  const std::vector<uint8_t> side = back_side_vertices(mesh, w->point_of_vertex, w->representative.size());
  if (!side.empty()) weld_by_key(mesh, &side, &w->point_of_vertex, &w->representative);
  w->point_count = w->representative.size();
}

// Point positions, padded with copies of the last point.
void copy_point_positions(const SkinnedMesh& mesh, WeldedMesh* w) {
  const size_t np = w->point_count, padded = padded_count(np);
  w->x.resize(padded);
  w->y.resize(padded);
  w->z.resize(padded);
  for (size_t p = 0; p < padded; ++p) {
    const size_t v = w->representative[p < np ? p : np - 1];
    w->x[p] = mesh.x[v];
    w->y[p] = mesh.y[v];
    w->z[p] = mesh.z[v];
  }
}

// Point influences, weights normalised to sum 1, padded with zeros.
void copy_point_influences(const SkinnedMesh& mesh, WeldedMesh* w) {
  const size_t np = w->point_count, padded = padded_count(np);
  w->influence_count = mesh.influence_count;
  for (uint32_t s = 0; s < mesh.influence_count; ++s) {
    w->joints[s].assign(padded, 0);
    w->weights[s].assign(padded, 0.0f);
  }
  for (size_t p = 0; p < np; ++p) {
    const size_t v = w->representative[p];
    float sum = 0;
    for (uint32_t s = 0; s < mesh.influence_count; ++s) sum += mesh.weights[s][v];
    for (uint32_t s = 0; s < mesh.influence_count; ++s) {
      w->joints[s][p] = mesh.weights[s][v] > 0 ? mesh.joints[s][v] : 0;
      w->weights[s][p] = mesh.weights[s][v] / sum;
    }
  }
}

// Wedges: identical render vertices (point, material, every attribute bit) are one.
void weld_wedges(const SkinnedMesh& mesh, WeldedMesh* w) {
  const size_t n = mesh.vertex_count(), nt = mesh.triangle_count();
  std::vector<uint32_t> material(n, ~0u);
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      uint32_t& m = material[mesh.indices[t * 3 + k]];
      m = std::min(m, mesh.materials[t]);
    }
  std::unordered_map<std::vector<uint32_t>, uint32_t, VectorHash> wedges;
  wedges.reserve(n);
  w->wedge_of_vertex.resize(n);
  std::vector<uint32_t> key;
  for (size_t v = 0; v < n; ++v) {
    key.clear();
    key.push_back(w->point_of_vertex[v]);
    key.push_back(material[v]);
    for (const VertexAttribute& a : mesh.attributes)
      for (uint32_t c = 0; c < a.component_count; ++c) key.push_back(float_bits(a.values[v * a.component_count + c]));
    w->wedge_of_vertex[v] = wedges.emplace(key, uint32_t(v)).first->second;
  }
}

// Triangles in point space; drop those that collapse to an edge or a point.
void map_triangles(const SkinnedMesh& mesh, WeldedMesh* w) {
  const size_t nt = mesh.triangle_count();
  w->triangle_points.reserve(nt * 3);
  w->triangle_vertices.reserve(nt * 3);
  w->triangle_source.reserve(nt);
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t v0 = w->wedge_of_vertex[mesh.indices[t * 3]], v1 = w->wedge_of_vertex[mesh.indices[t * 3 + 1]],
                   v2 = w->wedge_of_vertex[mesh.indices[t * 3 + 2]];
    const uint32_t a = w->point_of_vertex[v0], b = w->point_of_vertex[v1], c = w->point_of_vertex[v2];
    if (a == b || b == c || a == c) continue;
    w->triangle_points.insert(w->triangle_points.end(), {a, b, c});
    w->triangle_vertices.insert(w->triangle_vertices.end(), {v0, v1, v2});
    w->triangle_source.push_back(uint32_t(t));
  }
}

// Border edges: a directed edge a->b whose reverse b->a and duplicate a->b occur nowhere else.
// Count undirected edge uses per point pair through the CSR of the lower endpoint.
void find_border_edges(WeldedMesh* w) {
  const size_t kt = w->triangle_source.size();
  for (size_t t = 0; t < kt; ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = w->triangle_points[t * 3 + k], b = w->triangle_points[t * 3 + (k + 1) % 3];
      int uses = 0;
      for (uint32_t i = w->point_triangle_offsets[a]; i < w->point_triangle_offsets[a + 1]; ++i) {
        const uint32_t* tp = &w->triangle_points[size_t(w->point_triangles[i]) * 3];
        if (tp[0] == b || tp[1] == b || tp[2] == b) ++uses;
      }
      if (uses == 1) {
        w->border_edges.push_back(a);
        w->border_edges.push_back(b);
        w->border_edge_triangle.push_back(uint32_t(t));
      }
    }
  }
}

// The unit bind normal of triangle t; false (and a zero normal) when it has no area.
bool triangle_normal(const WeldedMesh& w, size_t t, double nrm[3]) {
  const uint32_t* c = &w.triangle_points[t * 3];
  const double e1[3] = {double(w.x[c[1]]) - w.x[c[0]], double(w.y[c[1]]) - w.y[c[0]], double(w.z[c[1]]) - w.z[c[0]]};
  const double e2[3] = {double(w.x[c[2]]) - w.x[c[0]], double(w.y[c[2]]) - w.y[c[0]], double(w.z[c[2]]) - w.z[c[0]]};
  nrm[0] = e1[1] * e2[2] - e1[2] * e2[1];
  nrm[1] = e1[2] * e2[0] - e1[0] * e2[2];
  nrm[2] = e1[0] * e2[1] - e1[1] * e2[0];
  const double len = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
  for (int i = 0; i < 3; ++i) nrm[i] = len > 0 ? nrm[i] / len : 0.0;
  return len > 0;
}

// Folds: interior edges whose two triangles' bind normals differ, found once from the lower
// triangle of each pair.
void find_fold_edges(WeldedMesh* w) {
  const size_t kt = w->triangle_source.size();
  for (size_t t = 0; t < kt; ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = w->triangle_points[t * 3 + k], b = w->triangle_points[t * 3 + (k + 1) % 3];
      uint32_t other = ~0u, uses = 0;
      for (uint32_t i = w->point_triangle_offsets[a]; i < w->point_triangle_offsets[a + 1]; ++i) {
        const uint32_t u = w->point_triangles[i];
        const uint32_t* tp = &w->triangle_points[size_t(u) * 3];
        if (tp[0] == b || tp[1] == b || tp[2] == b) {
          ++uses;
          if (u != t) other = u;
        }
      }
      if (uses != 2 || other < t) continue;
      double n1[3], n2[3];
      if (!triangle_normal(*w, t, n1) || !triangle_normal(*w, other, n2)) continue;
      const double d[3] = {n1[0] - n2[0], n1[1] - n2[1], n1[2] - n2[2]};
      if (0.25 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) <= 0.01) continue;
      w->fold_edges.insert(w->fold_edges.end(), {a, b});
      w->fold_edge_triangles.insert(w->fold_edge_triangles.end(), {uint32_t(t), other});
    }
  }
}

}  // namespace

WeldedMesh weld_mesh(const SkinnedMesh& mesh) {
  WeldedMesh w;
  weld_points(mesh, &w);
  copy_point_positions(mesh, &w);
  copy_point_influences(mesh, &w);
  weld_wedges(mesh, &w);
  map_triangles(mesh, &w);
  const size_t np = w.point_count;
  build_csr(w.triangle_points, 3, np, &w.point_triangle_offsets, &w.point_triangles);
  find_border_edges(&w);
  build_csr(w.border_edges, 2, np, &w.point_border_offsets, &w.point_borders);
  find_fold_edges(&w);
  build_csr(w.fold_edges, 2, np, &w.point_fold_offsets, &w.point_folds);
  return w;
}

}  // namespace poselod
