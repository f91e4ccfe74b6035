// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>

#include "gltf/gltf_io.h"
#include "measure/pose_aware_metro.h"
#include "measure/surface_distance.h"
#include "measure/test_poses.h"
#include "procedural/procedural_gltf.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

tinygltf::Model leg_model(size_t rings = 20, size_t segments = 12) {
  LegOptions o;
  o.rings = rings;
  o.segments = segments;
  tinygltf::Model m;
  std::string error;
  REQUIRE(rig_to_gltf(make_leg(o), &m, &error));
  return m;
}

// A small leg in its bind pose.
PosedGeometry bind_leg() {
  TestPose bind;
  bind.bind = true;
  return pose_scene(test::import_model(leg_model(8, 6)), bind);
}

Measurement measure(const ImportedScene& ref, const ImportedScene& cand, const TestPoseOptions& po, size_t samples = 4000) {
  std::vector<TestPose> poses;
  std::string error;
  REQUIRE(make_test_poses(ref, po, &poses, &error));
  PoseAwareMetro metro;
  MetroOptions mo;
  mo.samples = samples;
  REQUIRE(metro.init(ref, poses, mo, &error));
  Measurement m;
  REQUIRE(metro.measure(cand, &m, &error));
  return m;
}

}  // namespace

TEST_CASE("SurfaceIndex distances agree with brute force", "[tools][measure]") {
  const PosedGeometry g = bind_leg();
  SurfaceIndex index;
  std::string error;
  REQUIRE(index.build(g.positions, g.indices, &error));
  uint64_t state = 99;
  auto rnd = [&]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / 9007199254740992.0;
  };
  for (int i = 0; i < 300; ++i) {
    const float p[3] = {float(rnd() * 0.6 - 0.3), float(rnd() * 1.4 - 0.2), float(rnd() * 0.6 - 0.3)};
    const double pd[3] = {p[0], p[1], p[2]};
    double best = HUGE_VAL;
    for (size_t t = 0; t < g.triangle_count(); ++t) {
      double v[3][3];
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) v[k][c] = g.positions[size_t(g.indices[t * 3 + size_t(k)]) * 3 + size_t(c)];
      best = std::min(best, test::point_triangle_distance_sq(pd, v[0], v[1], v[2]));
    }
    CHECK(index.distance(p) == Approx(std::sqrt(best)).margin(1e-7));
  }
}

TEST_CASE("SurfaceIndex max_distance is the exact maximum above its floor", "[tools][measure]") {
  const PosedGeometry g = bind_leg();
  SurfaceIndex index;
  std::string error;
  REQUIRE(index.build(g.positions, g.indices, &error));
  // Points near the surface (the vertices pushed out a little) and a few far away.
  std::vector<float> points;
  uint64_t state = 5;
  auto rnd = [&]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return float(double(state >> 11) / 9007199254740992.0);
  };
  for (size_t v = 0; v < g.positions.size() / 3; ++v)
    for (int c = 0; c < 3; ++c) points.push_back(g.positions[v * 3 + size_t(c)] + 0.01f * (rnd() - 0.5f));
  for (int i = 0; i < 40; ++i) points.insert(points.end(), {rnd() - 0.5f, 2.0f * rnd() - 0.5f, rnd() - 0.5f});
  std::vector<double> d(points.size() / 3);
  for (size_t i = 0; i < d.size(); ++i) d[i] = index.distance(&points[i * 3]);
  const double exact = *std::max_element(d.begin(), d.end());
  std::vector<double> sorted = d;
  std::sort(sorted.begin(), sorted.end());
  REQUIRE(sorted[sorted.size() / 2] < 0.01);  // most points lie near the surface
  // Floors below, inside and above the distribution: max(floor, exact max), bit for bit.
  for (double floor : {0.0, sorted[sorted.size() / 2], sorted[sorted.size() - 3], exact, 2 * exact}) {
    const double m = index.max_distance(points.data(), d.size(), floor);
    CHECK(m == std::max(floor, exact));
  }
  CHECK(index.max_distance(points.data(), 0, 0.25) == 0.25);
}

TEST_CASE("Identical files measure zero in every pose", "[tools][measure]") {
  const ImportedScene leg = test::import_model(leg_model());
  TestPoseOptions po;
  po.sampled = 6;
  po.frames_per_clip = 5;
  const Measurement m = measure(leg, leg, po);
  REQUIRE(m.poses.size() == 1 + 5 + 6);
  for (const PoseDistance& p : m.poses) CHECK(p.distance.hausdorff < 1e-6 * m.diagonal);
  CHECK(m.hausdorff_max < 1e-6 * m.diagonal);
}

TEST_CASE("A candidate moved by d measures d in every pose", "[tools][measure]") {
  tinygltf::Model model = leg_model();
  const ImportedScene ref = test::import_model(model);
  // Move the whole rig by d: vertices, the root joint, and the inverse bind matrices with them.
  const float d[3] = {0.013f, -0.004f, 0.007f};
  const double len = std::sqrt(double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2]);
  tinygltf::Primitive& prim = model.meshes[0].primitives[0];
  std::vector<float> pos = test::accessor_values(model, prim.attributes["POSITION"]);
  for (size_t i = 0; i < pos.size(); ++i) pos[i] += d[i % 3];
  prim.attributes["POSITION"] = test::add_accessor(&model, pos, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
  std::vector<float> ibm = test::accessor_values(model, model.skins[0].inverseBindMatrices);
  for (size_t j = 0; j < ibm.size() / 16; ++j) {
    float* m = &ibm[j * 16];  // column-major: IBM * T(-d) adds -(A d) to the translation column
    for (int r = 0; r < 3; ++r) m[12 + r] -= m[0 + r] * d[0] + m[4 + r] * d[1] + m[8 + r] * d[2];
  }
  model.skins[0].inverseBindMatrices = test::add_accessor(&model, ibm, TINYGLTF_TYPE_MAT4, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
  for (int k = 0; k < 3; ++k) model.nodes[0].translation[size_t(k)] += d[k];
  const ImportedScene cand = test::import_model(model);
  TestPoseOptions po;
  po.frames_per_clip = 6;  // bind and clip frames (sampled poses carry the reference's root)
  const Measurement m = measure(ref, cand, po);
  REQUIRE(m.poses.size() == 7);
  for (const PoseDistance& p : m.poses) {
    CAPTURE(p.label);
    // The farthest points are where the surface faces along d (the tube slides along itself
    // elsewhere, so the mean distance is smaller than d).
    CHECK(p.distance.hausdorff == Approx(len).epsilon(0.02));
    CHECK(p.distance.mean < len);
    CHECK(p.distance.mean > 0.3 * len);
  }
}

TEST_CASE("Metro distances agree with a brute-force distance on small meshes", "[tools][measure]") {
  tinygltf::Model model = leg_model(10, 8);
  const ImportedScene ref = test::import_model(model);
  // A coarser candidate: fewer rings and fewer sides, so it lies off the reference everywhere.
  const ImportedScene cand = test::import_model(leg_model(5, 6));
  TestPoseOptions po;
  po.frames_per_clip = 2;
  std::vector<TestPose> poses;
  std::string error;
  REQUIRE(make_test_poses(ref, po, &poses, &error));
  for (const TestPose& pose : poses) {
    CAPTURE(pose.label);
    const PosedGeometry a = pose_scene(ref, pose), b = pose_scene(cand, pose);
    SurfaceIndex ia, ib;
    REQUIRE(ia.build(a.positions, a.indices, &error));
    REQUIRE(ib.build(b.positions, b.indices, &error));
    const SurfaceDistance d = surface_distance(a.positions, a.indices, ia, b.positions, b.indices, ib, 500, 3);
    // Brute force over the same samples.
    double max_ab = 0;
    const std::vector<float> sa = sample_surface(a.positions, a.indices, 500, 3);
    for (size_t s = 0; s < sa.size() / 3; ++s) {
      const double p[3] = {sa[s * 3], sa[s * 3 + 1], sa[s * 3 + 2]};
      double best = HUGE_VAL;
      for (size_t t = 0; t < b.triangle_count(); ++t) {
        double v[3][3];
        for (int k = 0; k < 3; ++k)
          for (int c = 0; c < 3; ++c) v[k][c] = b.positions[size_t(b.indices[t * 3 + size_t(k)]) * 3 + size_t(c)];
        best = std::min(best, test::point_triangle_distance_sq(p, v[0], v[1], v[2]));
      }
      max_ab = std::max(max_ab, std::sqrt(best));
    }
    CHECK(d.a_to_b.max >= max_ab - 1e-7);  // vertices are included too, so never smaller
    // The independent brute-force estimate from test_support agrees within sampling noise.
    std::vector<double> pa(a.positions.begin(), a.positions.end()), pb(b.positions.begin(), b.positions.end());
    const test::Distance bf = test::surface_distance(pa, a.indices, pb, b.indices, 4);
    CHECK(d.hausdorff == Approx(bf.hausdorff).epsilon(0.1));
    CHECK(d.rms == Approx(bf.rms).epsilon(0.15));
  }
}

TEST_CASE("measure is deterministic for any thread count and writes JSON", "[tools][measure][determinism]") {
  const std::string dir = test::temp_dir("measure_cli");
  std::string error, output;
  REQUIRE(save_gltf(leg_model(), dir + "/ref.glb", &error));
  REQUIRE(save_gltf(leg_model(10, 8), dir + "/cand.glb", &error));
  for (const char* threads : {"1", "2"})
    REQUIRE(test::run_poselod({"measure", dir + "/ref.glb", dir + "/cand.glb", "--sampled", "4", "--threads", threads,
                               "--json", dir + "/m" + threads + ".json"},
                              &output) == 0);
  CHECK(output.find("over poses: hausdorff mean") != std::string::npos);
  const std::string a = test::read_file(dir + "/m1.json"), b = test::read_file(dir + "/m2.json");
  CHECK(a == b);
  const nlohmann::json j = nlohmann::json::parse(a);
  CHECK(j["poses"].size() == 1 + 8 + 4);
  CHECK(j["aggregate"]["hausdorff_max"] >= j["aggregate"]["hausdorff_p95"]);
  CHECK(j["aggregate"]["hausdorff_p95"] >= j["aggregate"]["hausdorff_mean"]);
  CHECK(j["aggregate"]["hausdorff_mean_rel"].get<double>() ==
        Approx(j["aggregate"]["hausdorff_mean"].get<double>() / j["diagonal"].get<double>()));
  // Bad input gets a clear error.
  CHECK(test::run_poselod({"measure", dir + "/ref.glb", dir + "/missing.glb"}, &output) == 1);
  CHECK(output.find("missing.glb") != std::string::npos);
  CHECK(test::run_poselod({"measure", dir + "/ref.glb"}, &output) == 2);
}

namespace {

bool is_identity(const Affine3& a) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      if (a.m[r][c] != (r == c ? 1.0 : 0.0)) return false;
  return true;
}

// The node of the first skinned mesh.
int skinned_mesh_node(const tinygltf::Model& m) {
  for (size_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes[i].mesh >= 0 && m.nodes[i].skin >= 0) return int(i);
  FAIL("no skinned mesh node");
  return -1;
}

}  // namespace

TEST_CASE("A skinned file quantized as gltfpack does measures as its original, the bind pose included",
          "[tools][measure][quantized]") {
  const std::string dir = test::temp_dir("measure_quantized");
  std::string error, output;
  struct Variant {
    const char* name;
    int component_type;
    bool normalized;
    bool bent_rest;  // the knee's rest rotation turned by 30 degrees (the rest pose is not the bind
                     // pose), and the mesh node moved
  };
  for (const Variant& v : {Variant{"u16", TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false, false},
                           Variant{"u16n", TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true, false},
                           Variant{"s16n", TINYGLTF_COMPONENT_TYPE_SHORT, true, false},
                           Variant{"u16_bent", TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false, true}}) {
    CAPTURE(v.name);
    tinygltf::Model original = leg_model();
    if (v.bent_rest) {
      original.nodes[size_t(original.skins[0].joints[1])].rotation = {0, 0, std::sin(0.2618), std::cos(0.2618)};
      original.nodes[size_t(skinned_mesh_node(original))].translation = {0.5, 0, 0};  // ignored: a skinned mesh's node
    }
    const std::string original_path = dir + "/leg_" + v.name + "_original.glb", path = dir + "/leg_" + v.name + ".glb";
    REQUIRE(save_gltf(original, original_path, &error));
    const ImportedScene ref = test::import_model(original);
    REQUIRE(bind_frames(ref).size() == 1);
    CHECK(is_identity(bind_frames(ref)[0]));  // an ordinary file: the inverse bind matrices' pose
    tinygltf::Model quantized = original;
    const double step = test::quantize_positions(&quantized, skinned_mesh_node(quantized), v.component_type, v.normalized);
    REQUIRE(save_gltf(quantized, path, &error));
    const ImportedScene q = test::import_model(test::load_model(path));
    // The accessor values are the integers (or those over 65535 or 32767), far from the mesh.
    float lo[3], hi[3];
    const double diagonal = bind_bounds(ref, lo, hi);
    double raw_extent = 0;
    for (float x : q.meshes[0].geometry.y) raw_extent = std::max(raw_extent, double(std::fabs(x)));
    CHECK(std::fabs(raw_extent - diagonal) > 0.1 * diagonal);
    // The bind pose is where the skin puts the mesh with every skinning matrix the
    // dequantization: the original within half a step per coordinate.
    REQUIRE(bind_frames(q).size() == 1);
    CHECK_FALSE(is_identity(bind_frames(q)[0]));
    TestPose bind;
    bind.bind = true;
    const PosedGeometry a = pose_scene(ref, bind), b = pose_scene(q, bind);
    REQUIRE(a.positions.size() == b.positions.size());
    double worst = 0;
    for (size_t i = 0; i < a.positions.size(); ++i) worst = std::max(worst, double(std::fabs(a.positions[i] - b.positions[i])));
    CHECK(worst <= 0.5 * step + 1e-6);
    CHECK(bind_bounds(q, lo, hi) == Approx(diagonal).epsilon(1e-3));

    // `measure` both ways, in the bind pose, clip frames and sampled poses: every distance about a
    // quantization step (a vertex moves by at most half a step per coordinate), not millions of %.
    for (const bool quantized_reference : {false, true}) {
      CAPTURE(quantized_reference);
      const std::string json = dir + "/m.json";
      const std::string first = quantized_reference ? path : original_path, second = quantized_reference ? original_path : path;
      REQUIRE(test::run_poselod({"measure", first, second, "--frames-per-clip", "4", "--sampled", "4", "--samples", "2000",
                                 "--json", json, "--quiet"},
                                &output) == 0);
      CHECK(output.empty());
      const nlohmann::json j = nlohmann::json::parse(test::read_file(json));
      CHECK(j["diagonal"].get<double>() == Approx(diagonal).epsilon(1e-3));
      REQUIRE(j["poses"].size() == 1 + 4 + 4);
      CHECK(j["poses"][0]["pose"] == "bind");
      for (const nlohmann::json& p : j["poses"]) {
        CAPTURE(p["pose"].get<std::string>());
        CHECK(p["hausdorff"].get<double>() <= step);
      }
    }
  }
}

TEST_CASE("measure says when the two files share no joint and their motion cannot be compared", "[tools][measure]") {
  const std::string dir = test::temp_dir("measure_joints");
  std::string error, output;
  const tinygltf::Model original = leg_model(10, 8);
  REQUIRE(save_gltf(original, dir + "/leg.glb", &error));
  const std::vector<int> joints = original.skins[0].joints;
  REQUIRE(joints.size() >= 2);
  tinygltf::Model renamed = original, partly = original, unskinned = original;
  for (int j : joints) renamed.nodes[size_t(j)].name = "other_" + renamed.nodes[size_t(j)].name;
  partly.nodes[size_t(joints[0])].name = "other_" + partly.nodes[size_t(joints[0])].name;
  {
    tinygltf::Node& node = unskinned.nodes[size_t(skinned_mesh_node(unskinned))];
    node.skin = -1;
    for (tinygltf::Primitive& p : unskinned.meshes[size_t(node.mesh)].primitives) {
      p.attributes.erase("JOINTS_0");
      p.attributes.erase("WEIGHTS_0");
    }
    unskinned.skins.clear();
  }
  REQUIRE(save_gltf(renamed, dir + "/renamed.glb", &error));
  REQUIRE(save_gltf(partly, dir + "/partly.glb", &error));
  REQUIRE(save_gltf(unskinned, dir + "/unskinned.glb", &error));
  CHECK(matched_joints(test::import_model(original), test::import_model(renamed)) == 0);
  CHECK(matched_joints(test::import_model(original), test::import_model(partly)) == joints.size() - 1);
  CHECK(matched_joints(test::import_model(original), test::import_model(original)) == joints.size());

  // No joint in common: an error, not a distance; the JSON is not written.
  CHECK(test::run_poselod({"measure", dir + "/leg.glb", dir + "/renamed.glb", "--json", dir + "/m.json"}, &output) == 1);
  CAPTURE(output);
  CHECK(output == "poselod: error: no joint of " + dir + "/renamed.glb has the name of a joint of " + dir +
                      "/leg.glb (none of its " + std::to_string(joints.size()) + " joints match the reference's " +
                      std::to_string(joints.size()) +
                      "), so the motion cannot be compared (--clips none measures the bind pose alone)\n");
  CHECK_FALSE(test::file_exists(dir + "/m.json"));
  CHECK(test::run_poselod({"measure", dir + "/leg.glb", dir + "/unskinned.glb"}, &output) == 1);
  CHECK(output.find("unskinned.glb has no skin, so the poses of " + dir + "/leg.glb cannot move it") != std::string::npos);
  // The bind pose alone needs no joint in common.
  CHECK(test::run_poselod({"measure", dir + "/leg.glb", dir + "/renamed.glb", "--clips", "none", "--quiet"}, &output) == 0);
  // Some in common: measured, with a warning that says how many.
  CHECK(test::run_poselod({"measure", dir + "/leg.glb", dir + "/partly.glb"}, &output) == 0);
  CHECK(output.find("poselod: warning: only " + std::to_string(joints.size() - 1) + " of the " +
                    std::to_string(joints.size()) + " joints of " + dir + "/partly.glb match a joint of " + dir +
                    "/leg.glb by name") != std::string::npos);
  CHECK(output.find("over poses: hausdorff mean") != std::string::npos);
  CHECK(test::run_poselod({"measure", dir + "/leg.glb", dir + "/partly.glb", "--quiet"}, &output) == 0);
  CHECK(output.empty());
}

TEST_CASE("measure checks its --json file before loading anything", "[tools][measure][output-safety]") {
  const std::string dir = test::temp_dir("measure_json");
  std::string error, output;
  REQUIRE(save_gltf(leg_model(8, 6), dir + "/ref.glb", &error));
  REQUIRE(save_gltf(leg_model(6, 6), dir + "/cand.glb", &error));
  const std::string ref = test::read_file(dir + "/ref.glb");
  for (const std::string& file : {std::string("/ref.glb"), std::string("/./cand.glb")}) {
    CHECK(test::run_poselod({"measure", dir + "/ref.glb", dir + "/cand.glb", "--json", dir + file}, &output) == 1);
    CHECK(output.find("poselod: error: --json " + dir + file + " is the same file as the input") == 0);
  }
  CHECK(test::read_file(dir + "/ref.glb") == ref);
  CHECK(test::run_poselod({"measure", dir + "/ref.glb", dir + "/missing.glb", "--json", dir + "/no/m.json"}, &output) == 1);
  CHECK(output == "poselod: error: --json " + dir + "/no/m.json: the folder '" + dir + "/no' does not exist\n");
  CHECK(test::list_dir(dir) == std::vector<std::string>{"cand.glb", "ref.glb"});
}
