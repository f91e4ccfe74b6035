// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "poselod/offline/pose_sampler.h"
#include "poselod/offline/rig_tables.h"
#include "poselod/offline/simplify_job.h"
#include "procedural/procedural_rig.h"
#include "support/progressive_support.h"
#include "support/test_support.h"

using namespace poselod;
using test::table_poses;

namespace {

// An n x n grid of quads in the z = 0 plane, facing +Z. With `seam` the left and right halves have
// their own vertices along x = n/2 and UVs offset by 10 on the right; with `two_materials` the
// right half is material 1.
SkinnedMesh grid(int n, bool seam, bool two_materials) {
  SkinnedMesh m;
  VertexAttribute uv;
  uv.name = "TEXCOORD_0";
  uv.component_count = 2;
  auto vertex = [&](int x, int y, int side) {
    m.x.push_back(float(x));
    m.y.push_back(float(y));
    m.z.push_back(0.0f);
    uv.values.push_back(float(x) + (side ? 10.0f : 0.0f));
    uv.values.push_back(float(y));
    return uint32_t(m.x.size() - 1);
  };
  std::vector<uint32_t> id[2];
  const int half = n / 2;
  for (int side = 0; side < 2; ++side) {
    id[side].assign(size_t((n + 1) * (n + 1)), ~0u);
    for (int y = 0; y <= n; ++y)
      for (int x = 0; x <= n; ++x) {
        const bool mine = side == 0 ? x <= half : x >= half;
        if (!mine) continue;
        if (side == 1 && x == half && !(seam || two_materials)) {
          id[1][size_t(y * (n + 1) + x)] = id[0][size_t(y * (n + 1) + x)];
          continue;
        }
        id[side][size_t(y * (n + 1) + x)] = vertex(x, y, (seam || two_materials) ? side : 0);
      }
  }
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int side = x < half ? 0 : 1;
      auto at = [&](int xx, int yy) { return id[side][size_t(yy * (n + 1) + xx)]; };
      const uint32_t a = at(x, y), b = at(x + 1, y), c = at(x + 1, y + 1), d = at(x, y + 1);
      m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
      const uint32_t mat = two_materials ? uint32_t(side) : 0u;
      m.materials.insert(m.materials.end(), {mat, mat});
    }
  m.attributes.push_back(uv);
  return m;
}

SkinnedMesh simplify(const SkinnedMesh& mesh, const SkinningPoses* poses, SimplifyOptions options,
                     SimplifyStats* stats = nullptr, std::vector<CollapseRecord>* records = nullptr) {
  SkinnedMesh out;
  SimplifyJob job;
  job.mesh = &mesh;
  job.poses = poses;
  job.options = options;
  job.out_mesh = &out;
  job.out_stats = stats;
  job.out_records = records;
  std::string message;
  REQUIRE(job.run(&message) == Status::kOk);
  return out;
}

double area(const SkinnedMesh& m, size_t t, double* nz = nullptr) {
  const uint32_t a = m.indices[t * 3], b = m.indices[t * 3 + 1], c = m.indices[t * 3 + 2];
  const double e1[3] = {double(m.x[b]) - m.x[a], double(m.y[b]) - m.y[a], double(m.z[b]) - m.z[a]};
  const double e2[3] = {double(m.x[c]) - m.x[a], double(m.y[c]) - m.y[a], double(m.z[c]) - m.z[a]};
  const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
  if (nz) *nz = n[2];
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

}  // namespace

TEST_CASE("SimplifyJob validates its inputs", "[build][simplify]") {
  const ProceduralRig leg = make_leg();
  SkinnedMesh out;
  SimplifyJob job;
  std::string message;
  CHECK(job.validate(&message) == Status::kInvalidArgument);
  job.mesh = &leg.mesh;
  job.out_mesh = &out;
  CHECK(job.validate(&message) == Status::kInvalidArgument);  // pose method without poses
  CHECK(message.find("poses") != std::string::npos);
  job.options.method = Method::kStatic;
  CHECK(job.validate() == Status::kOk);
  job.options.influence_cap = 5;
  CHECK(job.validate(&message) == Status::kInvalidArgument);
  job.options.influence_cap = 4;
  SkinnedMesh bad = leg.mesh;
  bad.y[7] = std::nanf("");
  job.mesh = &bad;
  CHECK(job.validate(&message) == Status::kInvalidArgument);
  CHECK(message.find("NaN") != std::string::npos);
  CHECK(job.run() == Status::kInvalidArgument);
  CHECK(out.vertex_count() == 0);
}

TEST_CASE("SimplifyJob never removes or moves a locked vertex", "[build][simplify]") {
  const SkinnedMesh m = grid(8, false, false);
  // Lock the vertices of the grid's middle row: a polyline that must survive every collapse.
  std::vector<uint8_t> locked(m.vertex_count(), 0);
  std::set<std::pair<float, float>> row;
  for (size_t v = 0; v < m.vertex_count(); ++v)
    if (m.y[v] == 4.0f) locked[v] = 1, row.insert({m.x[v], m.y[v]});
  REQUIRE(row.size() == 9);
  SkinnedMesh out;
  SimplifyJob job;
  job.mesh = &m;
  job.out_mesh = &out;
  job.options.method = Method::kStatic;
  job.options.target_triangle_count = 2;
  std::vector<uint8_t> wrong(m.vertex_count() - 1, 0);
  job.locked_vertices = wrong;
  std::string message;
  CHECK(job.run(&message) == Status::kInvalidArgument);
  CHECK(message.find("locked_vertices") != std::string::npos);
  job.locked_vertices = locked;
  SimplifyStats stats;
  job.out_stats = &stats;
  REQUIRE(job.run(&message) == Status::kOk);
  CHECK(out.triangle_count() > 2);  // the locked row keeps triangles on both sides
  std::set<std::pair<float, float>> kept;
  for (size_t v = 0; v < out.vertex_count(); ++v)
    if (out.y[v] == 4.0f) kept.insert({out.x[v], out.y[v]});
  CHECK(kept == row);
  // Without the lock the same target is reached and the row does not survive.
  job.locked_vertices = {};
  REQUIRE(job.run(&message) == Status::kOk);
  CHECK(out.triangle_count() == 2);
}

TEST_CASE("SimplifyJob stops short, without error, on a tetrahedron", "[build][simplify]") {
  //   a closed tetrahedron: every edge collapse would leave two coincident faces
  SkinnedMesh m;
  m.x = {0, 1, 0, 0};
  m.y = {0, 0, 1, 0};
  m.z = {0, 0, 0, 1};
  m.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  m.materials = {0, 0, 0, 0};
  SimplifyOptions o;
  o.method = Method::kStatic;
  o.target_triangle_count = 0;
  SimplifyStats stats;
  const SkinnedMesh out = simplify(m, nullptr, o, &stats);
  CHECK_FALSE(stats.reached_target);
  CHECK(stats.collapse_count == 0);
  CHECK(out.triangle_count() == 4);
}

TEST_CASE("SimplifyJob keeps a flat square flat and its outline exact", "[build][simplify]") {
  const SkinnedMesh m = grid(8, false, false);
  for (Placement placement : {Placement::kOptimal, Placement::kSubset}) {
    SimplifyOptions o;
    o.method = Method::kStatic;
    o.placement = placement;
    o.target_triangle_count = 2;
    SimplifyStats stats;
    const SkinnedMesh out = simplify(m, nullptr, o, &stats);
    CHECK(stats.reached_target);
    CHECK(out.triangle_count() == 2);
    double total = 0;
    for (size_t t = 0; t < out.triangle_count(); ++t) {
      double nz = 0;
      total += area(out, t, &nz);
      CHECK(nz > 0);  // still facing +Z: nothing flipped
    }
    CHECK(total == Approx(64.0));
    CHECK(stats.max_error < 1e-4);
  }
}

TEST_CASE("SimplifyJob moves UV seams only along themselves", "[build][simplify][seam]") {
  const SkinnedMesh m = grid(8, true, false);
  for (Placement placement : {Placement::kOptimal, Placement::kSubset}) {
    SimplifyOptions o;
    o.method = Method::kStatic;
    o.placement = placement;
    o.target_triangle_count = 8;
    const SkinnedMesh out = simplify(m, nullptr, o);
    CHECK(out.triangle_count() <= 12);
    const std::vector<float>& uv = out.attributes[0].values;
    for (size_t t = 0; t < out.triangle_count(); ++t) {
      int right = 0;
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = out.indices[t * 3 + size_t(k)];
        const float offset = uv[v * 2] - out.x[v];
        right += offset > 5.0f;
        // Each vertex's UV still belongs to its side of the seam.
        CHECK((std::fabs(offset) < 1e-4f || std::fabs(offset - 10.0f) < 1e-4f));
        CHECK(uv[v * 2 + 1] == Approx(out.y[v]).margin(1e-4));
        if (placement == Placement::kSubset) {
          CHECK(out.x[v] == std::round(out.x[v]));  // subset: original grid positions, bit for bit
        }
      }
      CHECK((right == 0 || right == 3));  // no triangle spans the seam
    }
    // Both sides still meet along x = 4.
    std::set<float> seam_left, seam_right;
    for (size_t v = 0; v < out.vertex_count(); ++v)
      if (out.x[v] == 4.0f) (uv[v * 2] > 5.0f ? seam_right : seam_left).insert(out.y[v]);
    CHECK(seam_left == seam_right);
  }
}

TEST_CASE("SimplifyJob keeps material boundaries", "[build][simplify][material]") {
  const SkinnedMesh m = grid(8, false, true);
  SimplifyOptions o;
  o.method = Method::kStatic;
  o.target_triangle_count = 10;
  const SkinnedMesh out = simplify(m, nullptr, o);
  std::vector<int> material_of(out.vertex_count(), -1);
  double left_area = 0;
  for (size_t t = 0; t < out.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = out.indices[t * 3 + size_t(k)];
      if (material_of[v] < 0) material_of[v] = int(out.materials[t]);
      CHECK(material_of[v] == int(out.materials[t]));  // no vertex is shared across materials
      if (out.materials[t] == 0) CHECK(out.x[v] <= 4.0f);
      if (out.materials[t] == 1) CHECK(out.x[v] >= 4.0f);
    }
    if (out.materials[t] == 0) left_area += area(out, t);
  }
  CHECK(left_area == Approx(32.0));  // the boundary did not move
}

TEST_CASE("SimplifyJob output is valid for every method and placement", "[build][simplify]") {
  const ProceduralRig figure = make_figure(FigureOptions{48, 2});
  const SkinningPoses poses = table_poses(figure, 16);
  const size_t target = figure.mesh.triangle_count() / 10;
  for (Method method : {Method::kPose, Method::kStatic, Method::kDsd}) {
    for (Placement placement : {Placement::kOptimal, Placement::kSubset}) {
      CAPTURE(to_string(method), to_string(placement));
      SimplifyOptions o;
      o.method = method;
      o.placement = placement;
      o.target_triangle_count = target;
      SimplifyStats stats;
      const SkinnedMesh out = simplify(figure.mesh, &poses, o, &stats);
      CHECK(out.validate() == Status::kOk);
      CHECK(stats.reached_target);
      CHECK(double(out.triangle_count()) <= double(target) * 1.02);
      CHECK(double(out.triangle_count()) >= double(target) * 0.98);
      const test::Topology topo = test::topology(out);
      CHECK(topo.non_manifold_edges == 0);
      CHECK(topo.inconsistent_edges == 0);
      CHECK(topo.degenerate_triangles == 0);
      CHECK(topo.duplicate_triangles == 0);
      CHECK(topo.border_edges == 0);  // the figure is closed and stays closed
      for (size_t v = 0; v < out.vertex_count(); ++v) {
        double sum = 0;
        uint32_t used = 0;
        for (uint32_t s = 0; s < out.influence_count; ++s) {
          sum += out.weights[s][v];
          used += out.weights[s][v] > 0;
          if (out.weights[s][v] > 0) CHECK(out.joints[s][v] < out.joint_count);
        }
        CHECK(sum == Approx(1.0).margin(1e-5));
        CHECK(used <= o.influence_cap);
      }
    }
  }
}

TEST_CASE("SimplifyJob subset placement keeps the survivors' data untouched", "[build][simplify]") {
  const ProceduralRig figure = make_figure(FigureOptions{32, 1});
  const SkinningPoses poses = table_poses(figure, 8);
  SimplifyOptions o;
  o.placement = Placement::kSubset;
  o.target_triangle_count = figure.mesh.triangle_count() / 5;
  const SkinnedMesh out = simplify(figure.mesh, &poses, o);
  std::set<std::vector<float>> input;
  for (size_t v = 0; v < figure.mesh.vertex_count(); ++v) {
    std::vector<float> key = {figure.mesh.x[v], figure.mesh.y[v], figure.mesh.z[v]};
    for (uint32_t s = 0; s < 4; ++s) key.push_back(figure.mesh.weights[s][v]);
    for (const VertexAttribute& a : figure.mesh.attributes)
      for (uint32_t c = 0; c < a.component_count; ++c) key.push_back(a.values[v * a.component_count + c]);
    input.insert(key);
  }
  for (size_t v = 0; v < out.vertex_count(); ++v) {
    std::vector<float> key = {out.x[v], out.y[v], out.z[v]};
    for (uint32_t s = 0; s < 4; ++s) key.push_back(out.weights[s][v]);
    for (const VertexAttribute& a : out.attributes)
      for (uint32_t c = 0; c < a.component_count; ++c) key.push_back(a.values[v * a.component_count + c]);
    CHECK(input.count(key) == 1);
  }
}

TEST_CASE("SimplifyJob flips no face relative to the input surface", "[build][simplify]") {
  const ProceduralRig figure = make_figure(FigureOptions{40, 2});
  const SkinningPoses poses = table_poses(figure, 16);
  SimplifyOptions o;
  o.target_triangle_count = figure.mesh.triangle_count() / 10;
  const SkinnedMesh out = simplify(figure.mesh, &poses, o);
  // Each output face's normal agrees with the input surface at the face's centroid.
  const SkinnedMesh& in = figure.mesh;
  size_t flipped = 0;
  for (size_t t = 0; t < out.triangle_count(); ++t) {
    double c[3] = {0, 0, 0}, n[3];
    const uint32_t* f = &out.indices[t * 3];
    const double a[3] = {out.x[f[0]], out.y[f[0]], out.z[f[0]]}, b[3] = {out.x[f[1]], out.y[f[1]], out.z[f[1]]},
                 d[3] = {out.x[f[2]], out.y[f[2]], out.z[f[2]]};
    for (int i = 0; i < 3; ++i) c[i] = (a[i] + b[i] + d[i]) / 3;
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double best = HUGE_VAL;
    size_t best_t = 0;
    for (size_t s = 0; s < in.triangle_count(); ++s) {
      const uint32_t* g = &in.indices[s * 3];
      const double p0[3] = {in.x[g[0]], in.y[g[0]], in.z[g[0]]}, p1[3] = {in.x[g[1]], in.y[g[1]], in.z[g[1]]},
                   p2[3] = {in.x[g[2]], in.y[g[2]], in.z[g[2]]};
      const double dsq = test::point_triangle_distance_sq(c, p0, p1, p2);
      if (dsq < best) best = dsq, best_t = s;
    }
    const uint32_t* g = &in.indices[best_t * 3];
    const double q1[3] = {double(in.x[g[1]]) - in.x[g[0]], double(in.y[g[1]]) - in.y[g[0]], double(in.z[g[1]]) - in.z[g[0]]};
    const double q2[3] = {double(in.x[g[2]]) - in.x[g[0]], double(in.y[g[2]]) - in.y[g[0]], double(in.z[g[2]]) - in.z[g[0]]};
    const double m[3] = {q1[1] * q2[2] - q1[2] * q2[1], q1[2] * q2[0] - q1[0] * q2[2], q1[0] * q2[1] - q1[1] * q2[0]};
    if (n[0] * m[0] + n[1] * m[1] + n[2] * m[2] < 0) ++flipped;
  }
  CHECK(flipped == 0);
}

TEST_CASE("SimplifyJob stops at max_error and reports it", "[build][simplify]") {
  const ProceduralRig figure = make_figure(FigureOptions{32, 1});
  const SkinningPoses poses = table_poses(figure, 8);
  SimplifyOptions o;
  o.target_triangle_count = 0;
  o.max_error = 0.002;  // 2 mm on a 1.8 m figure
  SimplifyStats stats;
  std::vector<CollapseRecord> records;
  simplify(figure.mesh, &poses, o, &stats, &records);
  CHECK_FALSE(stats.reached_target);
  CHECK(stats.collapse_count > 100);
  CHECK(stats.max_error <= 0.002);
  REQUIRE(records.size() == stats.collapse_count);
  for (const CollapseRecord& r : records) CHECK(r.error <= 0.002f);
}

TEST_CASE("SimplifyJob is deterministic", "[build][simplify][determinism]") {
  const ProceduralRig figure = make_figure(FigureOptions{32, 1});
  const SkinningPoses poses = table_poses(figure, 8);
  SimplifyOptions o;
  o.target_triangle_count = figure.mesh.triangle_count() / 8;
  const SkinnedMesh a = simplify(figure.mesh, &poses, o), b = simplify(figure.mesh, &poses, o);
  CHECK(a.indices == b.indices);
  CHECK(a.x == b.x);
  CHECK(a.weights[0] == b.weights[0]);
  CHECK(a.attributes[0].values == b.attributes[0].values);
}

namespace {

// Output faces whose normal, in the given pose, opposes the normal of the input face they stand
// for: the input face closest to the output face's centroid in the bind pose (brute force). The
// correspondence is taken in the bind pose because a posed input can interpenetrate itself.
size_t posed_flips(const SkinnedMesh& in, const SkinnedMesh& out, const SkinningPoses& poses, size_t pose) {
  const SkinningPoses bind = SkinningPoses::make_bind_pose(poses.joint_count);
  const std::vector<double> bi = test::skin(in, bind), bo = test::skin(out, bind);
  const std::vector<double> pi = test::skin(in, poses, pose), po = test::skin(out, poses, pose);
  auto normal = [](const std::vector<double>& p, const uint32_t* f, double n[3]) {
    const double* a = &p[f[0] * 3];
    const double* b = &p[f[1] * 3];
    const double* c = &p[f[2] * 3];
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
  };
  size_t flips = 0;
  for (size_t t = 0; t < out.triangle_count(); ++t) {
    const uint32_t* f = &out.indices[t * 3];
    double c[3], n[3];
    for (int i = 0; i < 3; ++i) c[i] = (bo[f[0] * 3 + size_t(i)] + bo[f[1] * 3 + size_t(i)] + bo[f[2] * 3 + size_t(i)]) / 3;
    double best = HUGE_VAL;
    size_t best_t = 0;
    for (size_t s = 0; s < in.triangle_count(); ++s) {
      const uint32_t* g = &in.indices[s * 3];
      const double d = test::point_triangle_distance_sq(c, &bi[g[0] * 3], &bi[g[1] * 3], &bi[g[2] * 3]);
      if (d < best) best = d, best_t = s;
    }
    double m[3];
    normal(po, f, n);
    normal(pi, &in.indices[best_t * 3], m);
    if (n[0] * m[0] + n[1] * m[1] + n[2] * m[2] < 0) ++flips;
  }
  return flips;
}

}  // namespace

TEST_CASE("The sampled-pose flip check keeps faces from turning over in those poses", "[build][simplify]") {
  // The check stops each collapse from turning a face over in a check pose; it does not bound the
  // turn that many collapses add up to, so it lowers the count of posed inversions rather than
  // removing them. Measured over two targets, in all 24 poses (8 of them checked).
  const ProceduralRig figure = make_figure(FigureOptions{32, 2});
  const SkinningPoses poses = table_poses(figure, 24);
  size_t flips[2] = {0, 0};
  for (int check = 0; check < 2; ++check) {
    for (size_t div : {10, 20}) {
      SimplifyOptions o;
      o.target_triangle_count = figure.mesh.triangle_count() / div;
      o.pose_flip_check = check == 1;
      const SkinnedMesh out = simplify(figure.mesh, &poses, o);
      for (size_t p = 0; p < poses.pose_count; ++p) flips[check] += posed_flips(figure.mesh, out, poses, p);
    }
  }
  CAPTURE(flips[0], flips[1]);
  CHECK(double(flips[1]) < 0.75 * double(flips[0]));
}

TEST_CASE("Regularization evens out the triangulation of a flat region", "[build][simplify]") {
  // A flat grid with a bump: without regularization the flat part may keep long slivers;
  // the point quadrics pull towards even triangles (smaller largest edge).
  SkinnedMesh m = grid(16, false, false);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const float dx = m.x[v] - 12.0f, dy = m.y[v] - 12.0f;
    m.z[v] = 2.0f * std::exp(-(dx * dx + dy * dy) / 4.0f);
  }
  auto longest_edge = [](const SkinnedMesh& s) {
    double longest = 0;
    for (size_t t = 0; t < s.triangle_count(); ++t)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = s.indices[t * 3 + size_t(k)], b = s.indices[t * 3 + size_t((k + 1) % 3)];
        const double d = std::hypot(std::hypot(s.x[a] - s.x[b], s.y[a] - s.y[b]), s.z[a] - s.z[b]);
        longest = std::max(longest, d);
      }
    return longest;
  };
  SimplifyOptions o;
  o.method = Method::kStatic;
  o.target_triangle_count = 120;
  const SkinnedMesh plain = simplify(m, nullptr, o);
  o.regularize = 0.1f;
  const SkinnedMesh regular = simplify(m, nullptr, o);
  CHECK(longest_edge(regular) < longest_edge(plain));
  // Negative weights are refused; DSD takes the point quadrics in each pose.
  const ProceduralRig leg = make_leg();
  const SkinningPoses bind = SkinningPoses::make_bind_pose(2);
  SkinnedMesh out;
  SimplifyJob job;
  job.mesh = &leg.mesh;
  job.poses = &bind;
  job.out_mesh = &out;
  job.options.regularize = -1.0f;
  CHECK(job.validate() == Status::kInvalidArgument);
  job.options.regularize = 0.1f;
  CHECK(job.validate() == Status::kOk);
  job.options.method = Method::kDsd;
  CHECK(job.validate() == Status::kOk);
}

namespace {

// A blade: two sheets of an 8 x 8 grid meeting at their shared outline (a complete fold at the
// rim, no rim faces), the lower one a shallow lens 0.05 deep, so near the rim both sides are
// almost parallel, like a thin fin on a character.
SkinnedMesh blade(int n) {
  SkinnedMesh top = grid(n, false, false);
  const size_t nv = top.vertex_count();
  auto on_rim = [&](size_t v) { return top.x[v] == 0 || top.y[v] == 0 || top.x[v] == float(n) || top.y[v] == float(n); };
  // Corner triangles with three rim corners would be shared by both sheets: cut them off.
  std::vector<uint32_t> kept;
  for (size_t t = 0; t < top.triangle_count(); ++t) {
    const uint32_t* f = &top.indices[t * 3];
    if (!(on_rim(f[0]) && on_rim(f[1]) && on_rim(f[2]))) kept.insert(kept.end(), f, f + 3);
  }
  top.indices = kept;
  top.materials.assign(kept.size() / 3, 0);
  SkinnedMesh m = top;
  std::vector<uint32_t> lower(nv);
  for (size_t v = 0; v < nv; ++v) {
    if (on_rim(v)) {
      lower[v] = uint32_t(v);
      continue;
    }
    lower[v] = uint32_t(m.x.size());
    m.x.push_back(top.x[v]);
    m.y.push_back(top.y[v]);
    const double pi = 3.14159265358979323846;
    m.z.push_back(float(-0.05 * std::sin(pi * top.x[v] / n) * std::sin(pi * top.y[v] / n)));
    m.attributes[0].values.push_back(top.attributes[0].values[v * 2]);
    m.attributes[0].values.push_back(top.attributes[0].values[v * 2 + 1]);
  }
  for (size_t t = 0; t < top.triangle_count(); ++t) {
    m.indices.insert(m.indices.end(), {lower[top.indices[t * 3]], lower[top.indices[t * 3 + 2]], lower[top.indices[t * 3 + 1]]});
    m.materials.push_back(0);
  }
  return m;
}

}  // namespace

TEST_CASE("Fold planes keep the rim of a thin blade", "[build][simplify][fold]") {
  const SkinnedMesh b = blade(8);
  REQUIRE(b.validate() == Status::kOk);
  const test::Topology topo = test::topology(b);
  REQUIRE(topo.border_edges == 0);  // closed
  REQUIRE(topo.non_manifold_edges == 0);
  // Positions and indices of the vertices some triangle uses (the cut corners are unused).
  auto soup = [](const SkinnedMesh& m, std::vector<uint32_t>* idx) {
    std::vector<uint32_t> remap(m.vertex_count(), ~0u);
    std::vector<double> p;
    idx->clear();
    for (uint32_t i : m.indices) {
      if (remap[i] == ~0u) {
        remap[i] = uint32_t(p.size() / 3);
        p.insert(p.end(), {m.x[i], m.y[i], m.z[i]});
      }
      idx->push_back(remap[i]);
    }
    return p;
  };
  SimplifyOptions o;
  o.method = Method::kStatic;
  o.target_triangle_count = 24;
  o.fold_weight = 0.0f;
  const SkinnedMesh plain = simplify(b, nullptr, o);
  o.fold_weight = 1.0f;
  const SkinnedMesh folded = simplify(b, nullptr, o);
  // Without fold planes the rim slides inwards at little cost (the two sides' planes are nearly
  // parallel there); with them the blade keeps its outline.
  std::vector<uint32_t> ib, ip, iff;
  const std::vector<double> pb = soup(b, &ib), pp = soup(plain, &ip), pf = soup(folded, &iff);
  const test::Distance dp = test::surface_distance(pb, ib, pp, ip);
  const test::Distance df = test::surface_distance(pb, ib, pf, iff);
  CAPTURE(dp.hausdorff, df.hausdorff, plain.triangle_count(), folded.triangle_count());
  CHECK(df.hausdorff < 0.5 * dp.hausdorff);
}

TEST_CASE("DSD combines the per-pose errors as their power mean", "[build][simplify][dsd]") {
  const ProceduralRig figure = make_figure(FigureOptions{32, 1});
  SimplifyOptions o;
  o.method = Method::kDsd;
  o.target_triangle_count = figure.mesh.triangle_count() / 4;
  auto records_for = [&](const SkinningPoses& poses, float norm) {
    o.pose_norm = norm;
    std::vector<CollapseRecord> records;
    simplify(figure.mesh, &poses, o, nullptr, &records);
    REQUIRE(!records.empty());
    return records;
  };
  SECTION("one pose: every exponent gives that pose's error") {
    // The power mean of a single value is the value, so the collapses are the same ones.
    const SkinningPoses bind = SkinningPoses::make_bind_pose(figure.mesh.joint_count);
    const std::vector<CollapseRecord> mean = records_for(bind, 1.0f), rms = records_for(bind, 2.0f),
                                      high = records_for(bind, 7.5f);
    REQUIRE(rms.size() == mean.size());
    REQUIRE(high.size() == mean.size());
    for (size_t i = 0; i < mean.size(); ++i) {
      CAPTURE(i);
      REQUIRE(rms[i].removed == mean[i].removed);
      REQUIRE(high[i].kept == mean[i].kept);
      CHECK(rms[i].error == Approx(mean[i].error).epsilon(1e-4).margin(1e-9));
      CHECK(high[i].error == Approx(mean[i].error).epsilon(1e-4).margin(1e-9));
    }
  }
  SECTION("many poses: a higher exponent never makes the cheapest collapse cheaper") {
    // For every candidate the power mean grows with the exponent (power mean inequality), and the
    // first collapse is the cheapest valid one, so its error cannot fall as the exponent rises.
    const SkinningPoses poses = table_poses(figure, 8);
    const float first_mean = records_for(poses, 1.0f)[0].error;
    const float first_rms = records_for(poses, 2.0f)[0].error;
    const float first_high = records_for(poses, 8.0f)[0].error;
    CHECK(first_rms >= first_mean * (1 - 1e-6f));
    CHECK(first_high >= first_rms * (1 - 1e-6f));
    // And the bake really differs: the worst poses now weigh more.
    const std::vector<CollapseRecord> a = records_for(poses, 1.0f), b = records_for(poses, 4.0f);
    bool differ = a.size() != b.size();
    for (size_t i = 0; !differ && i < a.size(); ++i) differ = a[i].removed != b[i].removed || a[i].kept != b[i].kept;
    CHECK(differ);
  }
  SECTION("out-of-range exponents are refused") {
    SkinnedMesh out;
    SimplifyJob job;
    const SkinningPoses poses = table_poses(figure, 2);
    job.mesh = &figure.mesh;
    job.poses = &poses;
    job.out_mesh = &out;
    job.options.method = Method::kDsd;
    std::string message;
    for (float bad : {0.0f, 0.99f, 16.5f, std::nanf(""), HUGE_VALF}) {
      job.options.pose_norm = bad;
      CHECK(job.validate(&message) == Status::kInvalidArgument);
      CHECK(message.find("pose_norm") != std::string::npos);
    }
    job.options.pose_norm = 16.0f;
    CHECK(job.validate() == Status::kOk);
  }
}
