// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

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
