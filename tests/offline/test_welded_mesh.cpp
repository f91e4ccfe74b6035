// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <cmath>

#include "poselod/offline/simplify_job.h"
#include "poselod/offline/welded_mesh.h"

using namespace poselod;

namespace {

//  0---1   4---5      two quads side by side; 1/4 and 3/6 share positions (a UV seam)
//  | / |   | / |      vertex 8 duplicates vertex 0 exactly
//  2---3   6---7
SkinnedMesh seam_mesh() {
  SkinnedMesh m;
  const float xs[] = {0, 1, 0, 1, 1, 2, 1, 2, 0};
  const float ys[] = {1, 1, 0, 0, 1, 1, 0, 0, 1};
  for (int i = 0; i < 9; ++i) {
    m.x.push_back(xs[i]);
    m.y.push_back(ys[i]);
    m.z.push_back(0);
  }
  VertexAttribute uv;
  uv.name = "TEXCOORD_0";
  uv.component_count = 2;
  for (int i = 0; i < 9; ++i) {
    uv.values.push_back(i < 4 || i == 8 ? xs[i] * 0.5f : 0.5f + xs[i] * 0.25f);
    uv.values.push_back(ys[i]);
  }
  m.attributes.push_back(uv);
  m.indices = {8, 2, 1, 1, 2, 3, 4, 6, 5, 5, 6, 7, 0, 0, 3};  // the last triangle is degenerate
  m.materials = {0, 0, 0, 0, 0};
  return m;
}

}  // namespace

TEST_CASE("weld_mesh welds positions, keeps seams as wedges and drops degenerate triangles", "[build][weld]") {
  const SkinnedMesh m = seam_mesh();
  REQUIRE(m.validate() == Status::kOk);
  const WeldedMesh w = weld_mesh(m);
  CHECK(w.point_count == 6);
  CHECK(w.point_of_vertex[1] == w.point_of_vertex[4]);
  CHECK(w.point_of_vertex[3] == w.point_of_vertex[6]);
  CHECK(w.point_of_vertex[0] == w.point_of_vertex[8]);
  CHECK(w.wedge_of_vertex[8] == 0);  // identical data: one wedge
  CHECK(w.wedge_of_vertex[4] == 4);  // different UV: its own wedge
  CHECK(w.triangle_count() == 4);
  CHECK(w.triangle_vertices[0] == 0);
  // In point space the two quads form one 2x1 strip with 6 border edges.
  CHECK(w.border_edge_triangle.size() == 6);
  CHECK(w.x.size() % 16 == 0);
}

TEST_CASE("weld_mesh keeps vertices with different influences apart", "[build][weld]") {
  SkinnedMesh m = seam_mesh();
  m.influence_count = 4;
  m.joint_count = 2;
  for (uint32_t s = 0; s < 4; ++s) {
    m.joints[s].assign(9, 0);
    m.weights[s].assign(9, 0.0f);
  }
  for (size_t v = 0; v < 9; ++v) m.weights[0][v] = 1.0f;
  m.joints[0][4] = 1;  // vertex 4 shares 1's position but follows another joint
  REQUIRE(m.validate() == Status::kOk);
  const WeldedMesh w = weld_mesh(m);
  CHECK(w.point_of_vertex[1] != w.point_of_vertex[4]);
  CHECK(w.point_of_vertex[3] == w.point_of_vertex[6]);
  CHECK(w.point_count == 7);
}

namespace {

// A 2x1 strip of two quads (6 positions), front side vertices 0-5, then its back: the same six
// positions as vertices 6-11 with every triangle reversed. With `shared_corner`, the back's
// triangles use front vertex 0 instead of its own copy 6.
SkinnedMesh two_sided_strip(bool shared_corner) {
  SkinnedMesh m;
  const float xs[] = {0, 1, 2, 0, 1, 2}, ys[] = {1, 1, 1, 0, 0, 0};
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < 6; ++i) {
      m.x.push_back(xs[i]);
      m.y.push_back(ys[i]);
      m.z.push_back(0);
    }
  VertexAttribute normal;
  normal.name = "NORMAL";
  normal.component_count = 3;
  for (int v = 0; v < 12; ++v) normal.values.insert(normal.values.end(), {0.0f, 0.0f, v < 6 ? 1.0f : -1.0f});
  m.attributes.push_back(normal);
  const uint32_t front[] = {0, 3, 1, 1, 3, 4, 1, 4, 2, 2, 4, 5};
  for (uint32_t i : front) m.indices.push_back(i);
  for (size_t t = 0; t < 4; ++t)
    for (int c : {0, 2, 1}) {
      const uint32_t v = front[t * 3 + size_t(c)] + 6;
      m.indices.push_back(shared_corner && v == 6 ? 0 : v);
    }
  m.materials.assign(8, 0);
  return m;
}

}  // namespace

TEST_CASE("weld_mesh keeps the two sides of a two-sided sheet apart", "[build][weld]") {
  const SkinnedMesh m = two_sided_strip(false);
  REQUIRE(m.validate() == Status::kOk);
  const WeldedMesh w = weld_mesh(m);
  // Each side its own six points: two strips with open borders (6 border edges each), where one
  // welded surface would have had every edge used by a triangle facing each way.
  CHECK(w.point_count == 12);
  for (uint32_t v = 0; v < 6; ++v) CHECK(w.point_of_vertex[v] != w.point_of_vertex[v + 6]);
  CHECK(w.triangle_count() == 8);
  CHECK(w.border_edge_triangle.size() == 12);

  // The same strip without its back: the front welds as before (six points).
  SkinnedMesh one = m;
  one.indices.resize(12);
  one.materials.resize(4);
  CHECK(weld_mesh(one).point_count == 6);  // vertices 6-11 unused, welded onto 0-5 by position

  // A vertex that both sides use cannot be split: it stays one point with the others of its side.
  const WeldedMesh shared = weld_mesh(two_sided_strip(true));
  CHECK(shared.point_count == 11);
  CHECK(shared.point_of_vertex[0] != shared.point_of_vertex[7]);
}

TEST_CASE("SimplifyJob simplifies a two-sided sheet on both sides", "[build][weld]") {
  // A 9x9 two-sided grid: flat, so both sides go down to a few triangles at no error.
  SkinnedMesh m;
  const int n = 9;
  for (int side = 0; side < 2; ++side)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        m.x.push_back(float(i));
        m.y.push_back(float(j));
        m.z.push_back(0);
      }
  const uint32_t back = uint32_t(n * n);
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const uint32_t a = uint32_t(j * n + i), b = a + 1, c = a + uint32_t(n), d = c + 1;
      m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
    }
  const size_t front_count = m.indices.size();
  for (size_t k = 0; k < front_count; k += 3)
    m.indices.insert(m.indices.end(), {m.indices[k] + back, m.indices[k + 2] + back, m.indices[k + 1] + back});
  m.materials.assign(m.indices.size() / 3, 0);
  REQUIRE(m.validate() == Status::kOk);
  SkinnedMesh out;
  SimplifyStats stats;
  SimplifyJob job;
  job.mesh = &m;
  job.options.method = Method::kStatic;
  job.options.target_triangle_count = 8;
  job.out_mesh = &out;
  job.out_stats = &stats;
  REQUIRE(job.run() == Status::kOk);
  CHECK(stats.locked_point_count == 0);
  CHECK(out.triangle_count() <= 8);
  // Both sides still cover the whole grid: the areas facing +z and -z are each the grid's.
  double up = 0, down = 0;
  for (size_t t = 0; t < out.triangle_count(); ++t) {
    const uint32_t a = out.indices[t * 3], b = out.indices[t * 3 + 1], c = out.indices[t * 3 + 2];
    const double cz = (double(out.x[b]) - out.x[a]) * (double(out.y[c]) - out.y[a]) -
                      (double(out.y[b]) - out.y[a]) * (double(out.x[c]) - out.x[a]);
    (cz > 0 ? up : down) += 0.5 * std::fabs(cz);
  }
  const double area = double(n - 1) * double(n - 1);
  CHECK(up == Approx(area).epsilon(1e-6));
  CHECK(down == Approx(area).epsilon(1e-6));
}
