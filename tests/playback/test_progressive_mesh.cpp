// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "poselod/offline/pose_sampler.h"
#include "poselod/offline/rig_tables.h"
#include "poselod/offline/simplify_job.h"
#include "poselod/offline/welded_mesh.h"
#include "poselod/playback/progressive_mesh.h"
#include "procedural/procedural_rig.h"
#include "support/progressive_support.h"

using namespace poselod;
using test::Baked;
using test::bake;
using test::table_poses;

namespace {

// A triangle as the data of its corners (position, attributes, influences), rotated so the
// smallest corner comes first: equal triangles compare equal whatever the vertex numbering.
using Corner = std::vector<float>;
using Triangle = std::array<Corner, 3>;

Corner corner(const SkinnedMesh& m, uint32_t v) {
  Corner c = {m.x[v], m.y[v], m.z[v]};
  for (const VertexAttribute& a : m.attributes)
    for (uint32_t k = 0; k < a.component_count; ++k) c.push_back(a.values[size_t(v) * a.component_count + k]);
  for (uint32_t s = 0; s < m.influence_count; ++s) {
    if (m.weights[s][v] == 0) continue;
    c.push_back(float(m.joints[s][v]));
    c.push_back(m.weights[s][v]);
  }
  return c;
}

std::multiset<std::pair<uint32_t, Triangle>> triangles(const SkinnedMesh& m) {
  std::multiset<std::pair<uint32_t, Triangle>> out;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    Triangle tri = {corner(m, m.indices[t * 3]), corner(m, m.indices[t * 3 + 1]), corner(m, m.indices[t * 3 + 2])};
    const size_t first = size_t(std::min_element(tri.begin(), tri.end()) - tri.begin());
    std::rotate(tri.begin(), tri.begin() + long(first), tri.end());
    out.insert({m.materials[t], tri});
  }
  return out;
}

// The input's triangles as the simplifier sees them: identical corners merged, degenerate
// triangles dropped.
std::multiset<std::pair<uint32_t, Triangle>> input_triangles(const SkinnedMesh& mesh) {
  const WeldedMesh w = weld_mesh(mesh);
  SkinnedMesh kept = mesh;
  kept.indices.clear();
  kept.materials.clear();
  for (size_t t = 0; t < w.triangle_count(); ++t) {
    kept.indices.insert(kept.indices.end(), w.triangle_vertices.begin() + long(t * 3),
                        w.triangle_vertices.begin() + long(t * 3 + 3));
    kept.materials.push_back(mesh.materials[w.triangle_source[t]]);
  }
  return triangles(kept);
}

struct Buffers {
  std::vector<uint32_t> indices;
  std::vector<float> floats;
  std::vector<uint16_t> joints;
  std::vector<float> weights;
  explicit Buffers(const ProgressiveMeshView& v)
      : indices(size_t(v.triangle_count()) * 3),
        floats(size_t(v.vertex_count) * v.float_stride),
        joints(size_t(v.vertex_count) * v.influence_count),
        weights(size_t(v.vertex_count) * v.influence_count) {}
  PlaybackBuffers view() { return {indices, floats, joints, weights}; }
};

// The live part of the buffers: per material prefix of indices, vertex prefix of data.
std::vector<uint32_t> live_indices(const ProgressiveMeshView& v, const ProgressivePlayback& p, const Buffers& b) {
  std::vector<uint32_t> out;
  for (uint32_t m = 0; m < v.material_count; ++m)
    out.insert(out.end(), b.indices.begin() + long(v.material_offsets[m]) * 3,
               b.indices.begin() + long(v.material_offsets[m] + p.material_triangle_count(m)) * 3);
  return out;
}

}  // namespace

TEST_CASE("Progressive mesh: all splits give back the input exactly, no splits give the base", "[build][progressive]") {
  const ProceduralRig figure = make_figure(FigureOptions{32, 1});
  const SkinningPoses poses = table_poses(figure, 8);
  const auto original = input_triangles(figure.mesh);
  for (Method method : {Method::kPose, Method::kDsd}) {
    for (Placement placement : {Placement::kOptimal, Placement::kSubset}) {
      CAPTURE(to_string(method), to_string(placement));
      const Baked b = bake(figure.mesh, poses, method, placement, figure.mesh.triangle_count() / 10);
      const ProgressiveMeshView view = b.data.view();
      REQUIRE(view.validate() == Status::kOk);
      CHECK(view.triangle_count() == original.size());
      CHECK(view.base_triangle_count() < 200);  // went far past the 10% target
      CHECK(triangles(level_mesh(b.data, view.split_count)) == original);
      // The requested level is the same geometry as a plain run stopping at the target.
      const Baked plain = bake(figure.mesh, poses, method, placement, figure.mesh.triangle_count() / 10, false);
      CHECK(triangles(b.level) == triangles(plain.level));
      CHECK(b.stats.collapse_count == plain.stats.collapse_count);
      CHECK(b.stats.max_error == Approx(plain.stats.max_error));
      if (placement == Placement::kSubset) {
        CHECK(view.update_vertex.empty());  // one vertex buffer for every level
      } else {
        CHECK(!view.update_vertex.empty());
      }
    }
  }
}

namespace {

// Appends a separate piece to `mesh`: the given triangles over the given points, shifted by
// `offset` along x, bound to joint 0, every other attribute copied from vertex 0. A seam (a
// second texture coordinate at the piece's first point) when `seam` is set.
void add_piece(SkinnedMesh* mesh, const std::vector<std::array<float, 3>>& points, const std::vector<uint32_t>& tris,
               float offset, bool seam) {
  const uint32_t first = uint32_t(mesh->vertex_count());
  std::vector<uint32_t> corners = tris;
  if (seam) {  // the piece's point 0 again, as a second wedge
    corners[0] = uint32_t(points.size());
  }
  const size_t count = points.size() + (seam ? 1 : 0);
  for (size_t i = 0; i < count; ++i) {
    const std::array<float, 3>& p = points[i < points.size() ? i : 0];
    mesh->x.push_back(p[0] + offset);
    mesh->y.push_back(p[1]);
    mesh->z.push_back(p[2]);
    for (uint32_t sl = 0; sl < mesh->influence_count; ++sl) {
      mesh->joints[sl].push_back(0);
      mesh->weights[sl].push_back(sl == 0 ? 1.0f : 0.0f);
    }
    for (VertexAttribute& a : mesh->attributes)
      for (uint32_t k = 0; k < a.component_count; ++k)
        a.values.push_back(a.values[k] + (i >= points.size() && a.name == "TEXCOORD_0" ? 0.5f : 0.0f));
  }
  for (uint32_t c : corners) mesh->indices.push_back(first + c);
  for (size_t t = 0; t < tris.size() / 3; ++t) mesh->materials.push_back(0);
}

}  // namespace

TEST_CASE("Progressive mesh: small separate pieces keep a triangle in the base and every split validates",
          "[build][progressive]") {
  // Pieces that can collapse down to their last triangle: a lone triangle, a quad, a strip of four
  // triangles with a seam, and a closed tetrahedron. Collapsing a piece's last triangles would
  // leave its vertices without a parent; they must stay in the base instead.
  ProceduralRig figure = make_figure(FigureOptions{24, 1});
  SkinnedMesh& mesh = figure.mesh;
  add_piece(&mesh, {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}}, {0, 1, 2}, 10, false);
  add_piece(&mesh, {{0, 0, 0}, {0.1f, 0, 0}, {0.1f, 0.1f, 0}, {0, 0.1f, 0}}, {0, 1, 2, 0, 2, 3}, 20, false);
  add_piece(&mesh, {{0, 0, 0}, {0, 0.1f, 0}, {0.1f, 0, 0}, {0.1f, 0.1f, 0}, {0.2f, 0, 0}, {0.2f, 0.1f, 0}},
            {0, 2, 1, 1, 2, 3, 2, 4, 3, 3, 4, 5}, 30, true);
  add_piece(&mesh, {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}, {0, 0, 0.1f}}, {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3}, 40,
            false);
  REQUIRE(mesh.validate() == Status::kOk);
  const SkinningPoses poses = table_poses(figure, 4);
  for (Method method : {Method::kPose, Method::kStatic}) {
    for (Placement placement : {Placement::kOptimal, Placement::kSubset}) {
      CAPTURE(to_string(method), to_string(placement));
      const Baked b = bake(mesh, poses, method, placement, 0);
      const ProgressiveMeshView view = b.data.view();
      REQUIRE(view.validate() == Status::kOk);
      // Every piece is still there at the base: some base triangle lies at its offset.
      const SkinnedMesh base = level_mesh(b.data, 0);
      for (float offset : {10.0f, 20.0f, 30.0f, 40.0f}) {
        CAPTURE(offset);
        bool found = false;
        for (size_t t = 0; t < base.triangle_count(); ++t) found |= std::fabs(base.x[base.indices[t * 3]] - offset) < 1;
        CHECK(found);
      }
      CHECK(triangles(level_mesh(b.data, view.split_count)) == input_triangles(mesh));
    }
  }
}

TEST_CASE("Progressive playback: incremental level changes equal levels built from scratch", "[build][progressive]") {
  ProceduralRig figure = make_figure(FigureOptions{24, 1});
  const SkinningPoses poses = table_poses(figure, 8);
  // One material, and two (the figure's left and right halves), where added triangles go to two
  // regions of the index buffer.
  const int materials = GENERATE(1, 2);
  CAPTURE(materials);
  if (materials == 2) {
    SkinnedMesh& m = figure.mesh;
    size_t right = 0;
    for (size_t t = 0; t < m.triangle_count(); ++t) right += m.materials[t] = m.x[m.indices[t * 3]] > 0 ? 1u : 0u;
    REQUIRE(right > m.triangle_count() / 4);
    REQUIRE(right < m.triangle_count() * 3 / 4);
    // The level a target selects is still the plain bake's geometry.
    const size_t target = m.triangle_count() / 10;
    CHECK(triangles(bake(m, poses, Method::kPose, Placement::kOptimal, target).level) ==
          triangles(bake(m, poses, Method::kPose, Placement::kOptimal, target, false).level));
  }
  const Baked b = bake(figure.mesh, poses, Method::kPose, Placement::kOptimal, 0);
  const ProgressiveMeshView view = b.data.view();
  REQUIRE(view.material_count == uint32_t(materials));
  Buffers live(view), fresh(view);
  ProgressivePlayback p, q;
  REQUIRE(p.reset(view, live.view()) == Status::kOk);
  std::mt19937 rng(4);
  std::uniform_int_distribution<uint32_t> level(0, view.split_count);
  for (int step = 0; step < 60; ++step) {
    // Mostly small moves (nearby levels), sometimes big jumps.
    uint32_t target = step % 5 == 0 ? level(rng)
                                     : uint32_t(std::clamp<int64_t>(int64_t(p.split_count()) + int64_t(rng() % 41) - 20, 0,
                                                                    int64_t(view.split_count)));
    p.set_split_count(target);
    REQUIRE(q.reset(view, fresh.view()) == Status::kOk);
    q.set_split_count(target);
    CAPTURE(step, target);
    REQUIRE(p.split_count() == target);
    CHECK(p.triangle_count() == q.triangle_count());
    CHECK(p.triangle_count() == p.triangles_at(target));
    CHECK(live_indices(view, p, live) == live_indices(view, q, fresh));
    const size_t nv = size_t(p.vertex_count()) * view.float_stride;
    CHECK(std::equal(live.floats.begin(), live.floats.begin() + long(nv), fresh.floats.begin()));
    // Every live index refers to a live vertex.
    for (uint32_t i : live_indices(view, p, live)) REQUIRE(i < p.vertex_count());
  }
  // From scratch applying the first k collapses (as levels) matches level_mesh.
  p.set_split_count(view.split_count / 3);
  CHECK(triangles(level_mesh(b.data, view.split_count / 3)).size() == p.triangle_count());
}

TEST_CASE("Progressive playback: subset placement uses vertex prefixes and never changes vertex data",
          "[build][progressive]") {
  const ProceduralRig figure = make_figure(FigureOptions{24, 1});
  const SkinningPoses poses = table_poses(figure, 8);
  const Baked b = bake(figure.mesh, poses, Method::kPose, Placement::kSubset, 0);
  const ProgressiveMeshView view = b.data.view();
  Buffers buffers(view);
  // Fill the whole vertex buffer once, as an engine would, and play indices only.
  std::copy(view.vertex_floats.begin(), view.vertex_floats.end(), buffers.floats.begin());
  const std::vector<float> snapshot = buffers.floats;
  ProgressivePlayback p;
  PlaybackBuffers indices_only{buffers.indices, {}, {}, {}};
  REQUIRE(p.reset(view, indices_only) == Status::kOk);
  // Every vertex's data is one of the input's vertices, unchanged.
  std::set<std::vector<float>> input;
  for (size_t v = 0; v < figure.mesh.vertex_count(); ++v) {
    std::vector<float> c = {figure.mesh.x[v], figure.mesh.y[v], figure.mesh.z[v]};
    for (const VertexAttribute& a : figure.mesh.attributes)
      for (uint32_t k = 0; k < a.component_count; ++k) c.push_back(a.values[v * a.component_count + k]);
    input.insert(c);
  }
  for (uint32_t v = 0; v < view.vertex_count; ++v) {
    std::vector<float> c(view.vertex_floats.begin() + long(v) * view.float_stride,
                         view.vertex_floats.begin() + long(v + 1) * view.float_stride);
    REQUIRE(input.count(c) == 1);
  }
  for (uint32_t s : {0u, view.split_count / 4, view.split_count / 2, view.split_count, 7u}) {
    p.set_split_count(s);
    for (uint32_t i : live_indices(view, p, buffers)) REQUIRE(i < p.vertex_count());  // a prefix
  }
  CHECK(buffers.floats == snapshot);
}

TEST_CASE("Progressive playback: lookups, errors and geomorph targets", "[build][progressive]") {
  const ProceduralRig leg = make_leg();
  const SkinningPoses bind = SkinningPoses::make_bind_pose(2);
  const Baked b = bake(leg.mesh, bind, Method::kStatic, Placement::kOptimal, 0);
  const ProgressiveMeshView view = b.data.view();
  Buffers buffers(view);
  ProgressivePlayback p;
  REQUIRE(p.reset(view, buffers.view()) == Status::kOk);
  uint32_t previous = 0;
  for (uint32_t t = view.base_triangle_count(); t <= view.triangle_count(); t += 37) {
    const uint32_t s = p.splits_for_triangles(t);
    CHECK(p.triangles_at(s) <= t);
    if (s < view.split_count) CHECK(p.triangles_at(s + 1) > t);
    CHECK(s >= previous);
    previous = s;
  }
  CHECK(p.splits_for_triangles(view.triangle_count()) == view.split_count);
  CHECK(p.error_at(view.split_count) == 0.0f);
  for (uint32_t s = 1; s < view.split_count; ++s) CHECK(p.error_at(s) <= p.error_at(s - 1));
  const float e = p.error_at(view.split_count / 2);
  CHECK(p.error_at(p.splits_for_error(e)) <= e);
  // Geomorph: each vertex of a fine level maps to a vertex of the coarse level, through its parents.
  p.set_split_count(view.split_count);
  const uint32_t coarse = view.split_count / 2;
  std::vector<uint32_t> target(p.vertex_count());
  REQUIRE(p.geomorph_targets(coarse, target) == Status::kOk);
  const uint32_t limit = view.base_vertex_count + view.split_vertex_offsets[coarse];
  for (uint32_t v = 0; v < p.vertex_count(); ++v) {
    CHECK(target[v] < limit);
    if (v < limit) CHECK(target[v] == v);
  }
}

TEST_CASE("Geomorph start data is the coarse level: fine triangles collapse onto the coarse ones", "[build][progressive]") {
  const ProceduralRig figure = make_figure(FigureOptions{20, 1});
  const SkinningPoses poses = table_poses(figure, 8);
  const Baked b = bake(figure.mesh, poses, Method::kPose, Placement::kOptimal, 0);
  const ProgressiveMeshView view = b.data.view();
  REQUIRE(!view.update_vertex.empty());  // survivors' data changes between levels
  for (auto [coarse, fine] : {std::pair<uint32_t, uint32_t>{view.split_count / 3, view.split_count / 2},
                              {0, view.split_count}, {40, 41}}) {
    CAPTURE(coarse, fine);
    Buffers fb(view), cb(view);
    ProgressivePlayback p, q;
    REQUIRE(p.reset(view, fb.view()) == Status::kOk);
    REQUIRE(q.reset(view, cb.view()) == Status::kOk);
    p.set_split_count(fine);
    q.set_split_count(coarse);
    const uint32_t n = p.vertex_count();
    std::vector<uint32_t> target(n);
    std::vector<float> floats(size_t(n) * view.float_stride), weights(size_t(n) * view.influence_count);
    std::vector<uint16_t> joints(size_t(n) * view.influence_count);
    REQUIRE(p.geomorph(coarse, {target, floats, joints, weights}) == Status::kOk);
    // Each vertex starts at its target's data as the coarse level holds it.
    for (uint32_t v = 0; v < n; ++v) {
      REQUIRE(target[v] < q.vertex_count());
      for (uint32_t c = 0; c < view.float_stride; ++c)
        REQUIRE(floats[size_t(v) * view.float_stride + c] == cb.floats[size_t(target[v]) * view.float_stride + c]);
      for (uint32_t c = 0; c < view.influence_count; ++c) {
        REQUIRE(joints[size_t(v) * view.influence_count + c] == cb.joints[size_t(target[v]) * view.influence_count + c]);
        REQUIRE(weights[size_t(v) * view.influence_count + c] == cb.weights[size_t(target[v]) * view.influence_count + c]);
      }
    }
    // With the start data, the fine level's triangles that do not degenerate are exactly the
    // coarse level's: the morph starts from the coarse mesh, no pop.
    auto rotated = [](uint32_t a, uint32_t b2, uint32_t c) {
      std::array<uint32_t, 3> t = {a, b2, c};
      std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
      return t;
    };
    std::multiset<std::array<uint32_t, 3>> start, coarse_tris;
    const std::vector<uint32_t> fi = live_indices(view, p, fb), ci = live_indices(view, q, cb);
    for (size_t t = 0; t < fi.size(); t += 3) {
      const uint32_t a = target[fi[t]], b2 = target[fi[t + 1]], c = target[fi[t + 2]];
      if (a != b2 && b2 != c && a != c) start.insert(rotated(a, b2, c));
    }
    for (size_t t = 0; t < ci.size(); t += 3) coarse_tris.insert(rotated(ci[t], ci[t + 1], ci[t + 2]));
    CHECK(start == coarse_tris);
  }
}

TEST_CASE("ProgressiveMeshView::validate rejects inconsistent data", "[build][progressive]") {
  const ProceduralRig leg = make_leg();
  const SkinningPoses bind = SkinningPoses::make_bind_pose(2);
  const Baked b = bake(leg.mesh, bind, Method::kStatic, Placement::kOptimal, 0);
  REQUIRE(b.data.view().validate() == Status::kOk);
  auto broken = [&](auto mutate) {
    ProgressiveMeshData d = b.data;
    mutate(d);
    return d.view().validate() == Status::kCorruptData;
  };
  CHECK(broken([](ProgressiveMeshData& d) { d.base_indices[4] = d.vertex_count; }));
  CHECK(broken([](ProgressiveMeshData& d) { d.corner_fine[3] = d.vertex_count + 5; }));
  CHECK(broken([](ProgressiveMeshData& d) { d.added_triangle_slots[2] = d.added_triangle_slots[3]; }));
  CHECK(broken([](ProgressiveMeshData& d) { d.split_corner_offsets[5] = d.split_corner_offsets[6] + 1; }));
  CHECK(broken([](ProgressiveMeshData& d) { d.split_error[2] = d.split_error[0] + 1.0f; }));
  CHECK(broken([](ProgressiveMeshData& d) { d.vertex_floats.pop_back(); }));
  CHECK(broken([](ProgressiveMeshData& d) { d.vertex_parent[0] = d.vertex_count; }));
  CHECK(broken([](ProgressiveMeshData& d) { d.material_count = 0; }));
  REQUIRE(b.data.influence_count > 0);
  CHECK(broken([](ProgressiveMeshData& d) { d.vertex_joints[1] = uint16_t(d.joint_count); }));
  CHECK(broken([](ProgressiveMeshData& d) { d.vertex_joints.back() = uint16_t(d.joint_count + 3); }));
  CHECK(broken([](ProgressiveMeshData& d) { d.joint_count = 0; }));
  CHECK(broken([](ProgressiveMeshData& d) { d.vertex_weights.back() = NAN; }));
}
