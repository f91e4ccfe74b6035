// SPDX-License-Identifier: MIT
#include "procedural/surface_mesher.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

namespace poselod {
namespace procedural {

namespace {

int det3(int a[3], int b[3], int c[3]) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
}

// Corner c of a cube has offset (c & 1, (c >> 1) & 1, (c >> 2) & 1).
void corner_bits(int c, int out[3]) {
  out[0] = c & 1;
  out[1] = (c >> 1) & 1;
  out[2] = (c >> 2) & 1;
}

// The grid's field values, x fastest, then z, then y; none exactly 0.
std::vector<double> sample_field(const Field& field, V3 origin, double h, int nx, int ny, int nz) {
  const size_t sx = size_t(nx), sz = size_t(nz);
  std::vector<double> values(size_t(nx) * size_t(ny) * size_t(nz));
  for (int j = 0; j < ny; ++j)
    for (int k = 0; k < nz; ++k)
      for (int i = 0; i < nx; ++i) {
        double f = field(origin + V3{i * h, j * h, k * h});
        if (f == 0) f = 1e-12;  // no vertex exactly on a grid point
        values[(size_t(j) * sz + size_t(k)) * sx + size_t(i)] = f;
      }
  return values;
}

struct Mesher {
  V3 origin;
  double h;
  size_t sx, sz;
  std::vector<double> values;
  // Edge vertex ids for the grid points of the two vertex layers j and j + 1 of the current cube
  // layer: (k * nx + i) * 8 + offset code (bit 0 = +x, bit 1 = +y, bit 2 = +z).
  std::vector<int32_t> lower, upper;
  Surface s;
};

struct Cube {
  int i, j, k;
  double f[8];  // the field at the corners
};

// The cube at grid point (i, j, k); false when the surface does not cross it.
bool load_cube(const Mesher& m, int i, int j, int k, Cube* cube) {
  auto value = [&](int vi, int vj, int vk) { return m.values[(size_t(vj) * m.sz + size_t(vk)) * m.sx + size_t(vi)]; };
  cube->i = i;
  cube->j = j;
  cube->k = k;
  int negative = 0;
  for (int c = 0; c < 8; ++c) {
    cube->f[c] = value(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
    negative += cube->f[c] < 0 ? 1 : 0;
  }
  return negative != 0 && negative != 8;
}

// The vertex on the edge between corners ca and cb (comparable in the chain order).
uint32_t edge_vertex(Mesher* m, const Cube& cube, int ca, int cb) {
  const int lo = (ca & cb) == ca ? ca : cb;
  const int hi = lo == ca ? cb : ca;
  const int code = hi ^ lo;
  const int bi = cube.i + (lo & 1), bj = cube.j + ((lo >> 1) & 1), bk = cube.k + ((lo >> 2) & 1);
  std::vector<int32_t>& layer = bj == cube.j ? m->lower : m->upper;
  int32_t& slot = layer[(size_t(bk) * m->sx + size_t(bi)) * 8 + size_t(code)];
  if (slot < 0) {
    const double h = m->h;
    const double f0 = cube.f[lo], f1 = cube.f[hi];
    double t = f0 / (f0 - f1);
    t = std::min(std::max(t, 1e-3), 1.0 - 1e-3);
    const V3 p0 = m->origin + V3{bi * h, bj * h, bk * h};
    const V3 d = V3{double(code & 1), double((code >> 1) & 1), double((code >> 2) & 1)} * h;
    slot = int32_t(m->s.positions.size());
    m->s.positions.push_back(p0 + d * t);
  }
  return uint32_t(slot);
}

void emit_triangle(Surface* s, uint32_t a, uint32_t b, uint32_t c) {
  const V3 n = cross(s->positions[b] - s->positions[a], s->positions[c] - s->positions[a]);
  if (dot(n, n) == 0) return;  // zero area
  s->indices.push_back(a);
  s->indices.push_back(b);
  s->indices.push_back(c);
}

// One triangle around the lone corner L; its normal must point away from L if L is inside,
// towards L if outside. n . (P1 - L) has the sign of det(o1-L, o2-L, o3-L).
void mesh_lone_corner(Mesher* m, const Cube& cube, const int in[4], int n_in, const int out[4]) {
  const bool lone_inside = n_in == 1;
  const int lone = lone_inside ? in[0] : out[0];
  const int* others = lone_inside ? out : in;
  int l[3], o[3][3];
  corner_bits(lone, l);
  for (int n = 0; n < 3; ++n) {
    corner_bits(others[n], o[n]);
    for (int axis = 0; axis < 3; ++axis) o[n][axis] -= l[axis];
  }
  const int det = det3(o[0], o[1], o[2]);
  const uint32_t v0 = edge_vertex(m, cube, lone, others[0]);
  const uint32_t v1 = edge_vertex(m, cube, lone, others[1]);
  const uint32_t v2 = edge_vertex(m, cube, lone, others[2]);
  if ((det > 0) == lone_inside)
    emit_triangle(&m->s, v0, v1, v2);
  else
    emit_triangle(&m->s, v0, v2, v1);
}

// Inside a, b; outside c, d: the quad (ac, ad, bd, bc) faces outwards when
// det(b - a, c - a, d - a) > 0.
void mesh_quad(Mesher* m, const Cube& cube, const int in[4], const int out[4]) {
  const int a = in[0], b = in[1], c = out[0], d = out[1];
  int pa[3], e[3][3];
  corner_bits(a, pa);
  const int rel[3] = {b, c, d};
  for (int n = 0; n < 3; ++n) {
    corner_bits(rel[n], e[n]);
    for (int axis = 0; axis < 3; ++axis) e[n][axis] -= pa[axis];
  }
  uint32_t q[4] = {edge_vertex(m, cube, a, c), edge_vertex(m, cube, a, d), edge_vertex(m, cube, b, d),
                   edge_vertex(m, cube, b, c)};
  if (det3(e[0], e[1], e[2]) < 0) std::swap(q[1], q[3]);
  // Split along the shorter diagonal (internal to the tetrahedron).
  Surface* s = &m->s;
  const V3 d02 = s->positions[q[2]] - s->positions[q[0]];
  const V3 d13 = s->positions[q[3]] - s->positions[q[1]];
  if (dot(d02, d02) <= dot(d13, d13)) {
    emit_triangle(s, q[0], q[1], q[2]);
    emit_triangle(s, q[0], q[2], q[3]);
  } else {
    emit_triangle(s, q[1], q[2], q[3]);
    emit_triangle(s, q[1], q[3], q[0]);
  }
}

// The six tetrahedra of the cube, each a chain of corners from 0 to 7.
void mesh_cube(Mesher* m, const Cube& cube) {
  static const int kChains[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                                    {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  for (const auto& chain : kChains) {
    int in[4], out[4], n_in = 0, n_out = 0;
    for (int c : chain) {
      if (cube.f[c] < 0)
        in[n_in++] = c;
      else
        out[n_out++] = c;
    }
    if (n_in == 0 || n_out == 0) continue;
    if (n_in == 1 || n_out == 1)
      mesh_lone_corner(m, cube, in, n_in, out);
    else
      mesh_quad(m, cube, in, out);
  }
}

}  // namespace

Surface extract_surface(const Field& field, V3 origin, double h, int nx, int ny, int nz) {
  Mesher m;
  m.origin = origin;
  m.h = h;
  m.sx = size_t(nx);
  m.sz = size_t(nz);
  m.values = sample_field(field, origin, h, nx, ny, nz);
  m.lower.assign(m.sx * m.sz * 8, -1);
  m.upper.assign(m.sx * m.sz * 8, -1);
  for (int j = 0; j + 1 < ny; ++j) {
    if (j > 0) {
      std::swap(m.lower, m.upper);
      std::fill(m.upper.begin(), m.upper.end(), -1);
    }
    for (int k = 0; k + 1 < nz; ++k)
      for (int i = 0; i + 1 < nx; ++i) {
        Cube cube;
        if (load_cube(m, i, j, k, &cube)) mesh_cube(&m, cube);
      }
  }
  return std::move(m.s);
}

void smooth_surface(const Field& field, double h, size_t iterations, Surface* s) {
  const size_t nv = s->positions.size(), nt = s->indices.size() / 3;
  if (iterations == 0 || nv == 0) return;
  // Neighbour lists (CSR, sorted and unique per vertex).
  std::vector<uint32_t> start(nv + 1, 0);
  for (uint32_t v : s->indices) start[v + 1] += 2;
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1), neighbours(start[nv]);
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t* tri = &s->indices[t * 3];
    for (int c = 0; c < 3; ++c) {
      neighbours[fill[tri[c]]++] = tri[(c + 1) % 3];
      neighbours[fill[tri[c]]++] = tri[(c + 2) % 3];
    }
  }
  std::vector<uint32_t> nb_start(nv + 1, 0), nb;
  nb.reserve(neighbours.size() / 2);
  for (size_t v = 0; v < nv; ++v) {
    auto first = neighbours.begin() + start[v], last = neighbours.begin() + start[v + 1];
    std::sort(first, last);
    last = std::unique(first, last);
    nb.insert(nb.end(), first, last);
    nb_start[v + 1] = uint32_t(nb.size());
  }

  std::vector<V3> next(nv);
  std::vector<uint8_t> moved(nv);
  const double max_step = 0.5 * h;
  for (size_t it = 0; it < iterations; ++it) {
    const std::vector<V3>& cur = s->positions;
    for (size_t v = 0; v < nv; ++v) {
      const V3 p = cur[v];
      next[v] = p;
      moved[v] = 0;
      const uint32_t b = nb_start[v], e = nb_start[v + 1];
      if (b == e) continue;
      V3 avg;
      for (uint32_t m = b; m < e; ++m) avg = avg + cur[nb[m]];
      avg = avg * (1.0 / double(e - b));
      const V3 g = field.gradient(p);
      const double gg = dot(g, g);
      if (!(gg > 1e-12)) continue;
      V3 delta = avg - p;
      delta = delta - g * (dot(delta, g) / gg);
      V3 q = p + delta * 0.5;
      V3 gq = field.gradient(q);
      double gq2 = dot(gq, gq);
      if (!(gq2 > 1e-12)) continue;
      for (int step = 0; step < 2; ++step) q = q - gq * (field(q) / gq2);
      const V3 shift = q - p;
      if (!(dot(shift, shift) < max_step * max_step)) continue;  // also rejects NaN
      next[v] = q;
      moved[v] = 1;
    }
    // Undo moves that flip or collapse a triangle, until none does.
    for (;;) {
      bool changed = false;
      for (size_t t = 0; t < nt; ++t) {
        const uint32_t* tri = &s->indices[t * 3];
        if (!moved[tri[0]] && !moved[tri[1]] && !moved[tri[2]]) continue;
        const V3 n_old = cross(cur[tri[1]] - cur[tri[0]], cur[tri[2]] - cur[tri[0]]);
        const V3 n_new = cross(next[tri[1]] - next[tri[0]], next[tri[2]] - next[tri[0]]);
        if (dot(n_old, n_new) > 0 && dot(n_new, n_new) > 1e-6 * dot(n_old, n_old)) continue;
        for (int c = 0; c < 3; ++c) {
          if (moved[tri[c]]) {
            next[tri[c]] = cur[tri[c]];
            moved[tri[c]] = 0;
            changed = true;
          }
        }
      }
      if (!changed) break;
    }
    s->positions.swap(next);
  }
}

}  // namespace procedural
}  // namespace poselod
