// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include "procedural/procedural_rig.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

void check_weights(const SkinnedMesh& m) {
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    double sum = 0;
    for (uint32_t s = 0; s < m.influence_count; ++s) sum += m.weights[s][v];
    REQUIRE(sum == Approx(1.0).margin(1e-5));
  }
}

}  // namespace

TEST_CASE("make_leg builds the paper's open tube with a UV seam", "[tools][procedural]") {
  LegOptions o;
  o.rings = 10;
  o.segments = 8;
  const ProceduralRig leg = make_leg(o);
  CHECK(leg.skeleton.validate() == Status::kOk);
  CHECK(leg.mesh.validate() == Status::kOk);
  CHECK(leg.mesh.vertex_count() == 10 * 9);
  CHECK(leg.mesh.triangle_count() == 9 * 8 * 2);
  const test::Topology t = test::topology(leg.mesh);
  CHECK(t.border_edges == 16);  // both open ends; the seam welds by position
  CHECK(t.non_manifold_edges == 0);
  CHECK(t.inconsistent_edges == 0);
  CHECK(t.degenerate_triangles == 0);
  check_weights(leg.mesh);
  REQUIRE(leg.clips.size() == 1);
  CHECK(leg.clips[0].name == "Bend");
  CHECK(leg.clips[0].validate(leg.skeleton) == Status::kOk);
}

TEST_CASE("make_figure builds a closed, consistently oriented humanoid", "[tools][procedural]") {
  const ProceduralRig a = make_figure(FigureOptions{40, 2});
  CHECK(a.skeleton.nodes.size() == 25);
  CHECK(a.skeleton.validate() == Status::kOk);
  CHECK(a.mesh.validate() == Status::kOk);
  const test::Topology t = test::topology(a.mesh);
  CHECK(t.border_edges == 0);
  CHECK(t.non_manifold_edges == 0);
  CHECK(t.inconsistent_edges == 0);
  CHECK(t.degenerate_triangles == 0);
  CHECK(t.duplicate_triangles == 0);
  check_weights(a.mesh);
  CHECK(a.clips.size() == 2);
  for (const AnimationClip& c : a.clips) CHECK(c.validate(a.skeleton) == Status::kOk);
  // Deterministic, and the triangle count grows with the resolution.
  const ProceduralRig b = make_figure(FigureOptions{40, 2});
  CHECK(a.mesh.x == b.mesh.x);
  CHECK(a.mesh.indices == b.mesh.indices);
  const ProceduralRig c = make_figure(FigureOptions{80, 2});
  CHECK(c.mesh.triangle_count() > 3 * a.mesh.triangle_count());
}
