// SPDX-License-Identifier: MIT
// The glTF variants a bake must read and write back: 8 influences (JOINTS_1/WEIGHTS_1),
// unsigned short joints and weights, non-indexed primitives, strips and fans, tangents, colours,
// custom attributes, morph targets, several skins in one file, quantized positions and singular
// inverse bind matrices; and the messages for a cut .glb and for names that are not text.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gltf/gltf_import.h"
#include "gltf/gltf_io.h"
#include "procedural/procedural_gltf.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

using test::rig_model;

namespace {

tinygltf::Model bake(const tinygltf::Model& in, const std::string& name, const std::vector<std::string>& extra,
                     nlohmann::json* report = nullptr) {
  const std::string dir = test::temp_dir("import_" + name);
  std::string error, output;
  REQUIRE(save_gltf(in, dir + "/in.glb", &error));
  std::vector<std::string> args = {"bake", dir + "/in.glb", "-o", dir + "/out.glb", "--report", dir + "/r.json", "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  const int rc = test::run_poselod(args, &output);
  INFO(output);
  REQUIRE(rc == 0);
  if (report) *report = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  tinygltf::Model out;
  std::vector<std::string> warnings;
  REQUIRE(load_gltf(dir + "/out.glb", &out, &error, &warnings));
  ImportedScene scene;
  REQUIRE(import_scene(out, &scene, &error));  // the output is valid input again
  return out;
}

int attr(const tinygltf::Model& m, size_t mesh, const char* name) {
  const auto& a = m.meshes[mesh].primitives[0].attributes;
  auto it = a.find(name);
  return it == a.end() ? -1 : it->second;
}

}  // namespace

TEST_CASE("Eight influences in unsigned short joints and weights are read, capped and quantized exactly",
          "[tools][gltf][import]") {
  tinygltf::Model m = rig_model(make_figure(FigureOptions{24, 1}));
  auto& attrs = m.meshes[0].primitives[0].attributes;
  const std::vector<float> j0 = test::accessor_values(m, attrs["JOINTS_0"]);
  std::vector<float> w0 = test::accessor_values(m, attrs["WEIGHTS_0"]);
  const size_t nv = w0.size() / 4;
  std::vector<float> j1(nv * 4), w1(nv * 4);
  for (size_t v = 0; v < nv; ++v) {
    for (int k = 0; k < 4; ++k) {
      w0[v * 4 + size_t(k)] *= 0.92f;
      j1[v * 4 + size_t(k)] = float(20 + k);  // Left/RightToeBase region joints, distinct from set 0 mostly
      w1[v * 4 + size_t(k)] = 0.02f;
    }
  }
  attrs["JOINTS_0"] = test::add_accessor(&m, j0, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false);
  attrs["WEIGHTS_0"] = test::add_accessor(&m, w0, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true);
  attrs["JOINTS_1"] = test::add_accessor(&m, j1, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false);
  attrs["WEIGHTS_1"] = test::add_accessor(&m, w1, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true);

  for (const char* cap : {"8", "4"}) {
    CAPTURE(cap);
    const tinygltf::Model out = bake(m, std::string("eight_") + cap, {"--ratio", "0.2", "--influences", cap});
    REQUIRE(attr(out, 0, "JOINTS_1") >= 0);
    REQUIRE(attr(out, 0, "WEIGHTS_1") >= 0);
    CHECK(out.accessors[size_t(attr(out, 0, "WEIGHTS_1"))].componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
    CHECK(out.accessors[size_t(attr(out, 0, "JOINTS_0"))].componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
    const std::vector<float> a = test::accessor_values(out, attr(out, 0, "WEIGHTS_0"));
    const std::vector<float> b = test::accessor_values(out, attr(out, 0, "WEIGHTS_1"));
    size_t max_used = 0;
    for (size_t v = 0; v < a.size() / 4; ++v) {
      long sum = 0;
      size_t used = 0;
      for (int k = 0; k < 4; ++k) {
        sum += std::lround(a[v * 4 + size_t(k)] * 65535.0) + std::lround(b[v * 4 + size_t(k)] * 65535.0);
        used += (a[v * 4 + size_t(k)] > 0) + (b[v * 4 + size_t(k)] > 0);
      }
      CHECK(sum == 65535);
      max_used = std::max(max_used, used);
    }
    CHECK(max_used == size_t(std::atoi(cap)));
  }
}

TEST_CASE("More than eight influences: the eight strongest of each vertex are kept, with a warning",
          "[tools][gltf][import]") {
  tinygltf::Model m = rig_model(make_leg(LegOptions{}));
  auto& attrs = m.meshes[0].primitives[0].attributes;
  const size_t nv = m.accessors[size_t(attrs["POSITION"])].count;
  // Set 0 as it is (two joints), sets 1 and 2 weak except one strong influence in set 2.
  std::vector<float> j1(nv * 4, 0.0f), w1(nv * 4, 0.001f), j2(nv * 4, 1.0f), w2(nv * 4, 0.001f);
  for (size_t v = 0; v < nv; ++v) w2[v * 4 + 3] = 5.0f;  // joint 1, far the strongest after normalizing
  attrs["JOINTS_1"] = test::add_accessor(&m, j1, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, false);
  attrs["WEIGHTS_1"] = test::add_accessor(&m, w1, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
  attrs["JOINTS_2"] = test::add_accessor(&m, j2, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, false);
  attrs["WEIGHTS_2"] = test::add_accessor(&m, w2, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
  ImportedScene scene;
  std::string error;
  REQUIRE(import_scene(m, &scene, &error));
  const SkinnedMesh& g = scene.meshes[0].geometry;
  REQUIRE(g.influence_count == 8);
  for (size_t v = 0; v < g.vertex_count(); ++v) {
    // The strong influence of set 2 is among the kept eight and dominates the normalized weights.
    double on_joint_1 = 0, sum = 0;
    for (uint32_t s = 0; s < 8; ++s) {
      sum += g.weights[s][v];
      if (g.joints[s][v] == 1) on_joint_1 += g.weights[s][v];
    }
    CHECK(sum == Approx(1.0).margin(1e-5));
    CHECK(on_joint_1 > 0.8);
  }
  bool warned = false;
  for (const std::string& w : scene.warnings) warned |= w.find("eight strongest") != std::string::npos;
  CHECK(warned);
}

TEST_CASE("Non-indexed primitives weld into the same mesh", "[tools][gltf][import]") {
  tinygltf::Model indexed = rig_model(make_figure(FigureOptions{24, 1}));
  tinygltf::Model expanded = indexed;
  test::expand_indices(&expanded);
  REQUIRE(expanded.meshes[0].primitives[0].indices == -1);
  nlohmann::json ra, rb;
  bake(indexed, "indexed", {"--ratio", "0.1"}, &ra);
  bake(expanded, "expanded", {"--ratio", "0.1"}, &rb);
  CHECK(rb["triangles"]["after"] == ra["triangles"]["after"]);
  CHECK(rb["meshes"][0]["points"] == ra["meshes"][0]["points"]);
  // Identical corners became shared vertices again: not three per triangle.
  CHECK(rb["vertices"]["after"].get<double>() < 1.1 * ra["vertices"]["after"].get<double>());
}

TEST_CASE("Triangle strips and fans are converted and simplified", "[tools][gltf][import]") {
  tinygltf::Model m = rig_model(make_leg());
  // A static ribbon as a strip (2 x 41 vertices) and a disc as a fan, in a second mesh.
  std::vector<float> strip, fan;
  for (int i = 0; i <= 40; ++i) {
    const float x = float(i) * 0.05f, z = 0.02f * std::sin(float(i) * 0.3f);
    strip.insert(strip.end(), {x, 0.0f, z, x, 0.1f, z});
  }
  fan.insert(fan.end(), {0, 0, 0});
  for (int i = 0; i <= 32; ++i) {
    const float a = float(i) / 32.0f * 6.2831853f;
    fan.insert(fan.end(), {std::cos(a), std::sin(a), 0.05f * std::cos(3 * a)});
  }
  tinygltf::Mesh mesh;
  mesh.name = "ribbons";
  for (const auto* p : {&strip, &fan}) {
    tinygltf::Primitive prim;
    prim.mode = p == &strip ? TINYGLTF_MODE_TRIANGLE_STRIP : TINYGLTF_MODE_TRIANGLE_FAN;
    prim.attributes["POSITION"] = test::add_accessor(&m, *p, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
    mesh.primitives.push_back(prim);
  }
  m.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = int(m.meshes.size() - 1);
  m.nodes.push_back(node);
  m.scenes[0].nodes.push_back(int(m.nodes.size() - 1));
  nlohmann::json r;
  const tinygltf::Model out = bake(m, "strips", {"--ratio", "0.5"}, &r);
  REQUIRE(out.meshes[1].primitives.size() == 2);
  for (const auto& p : out.meshes[1].primitives) CHECK(p.mode == TINYGLTF_MODE_TRIANGLES);
  CHECK(r["meshes"][1]["triangles"]["before"] == 80 + 32);
  CHECK(r["meshes"][1]["skinned"] == false);
}

TEST_CASE("Tangents, colours, custom attributes and morph targets are carried", "[tools][gltf][import]") {
  const ProceduralRig leg = make_leg();
  tinygltf::Model m = rig_model(leg);
  tinygltf::Primitive& p = m.meshes[0].primitives[0];
  const size_t nv = leg.mesh.vertex_count();
  std::vector<float> tangent, color, id, delta;
  for (size_t v = 0; v < nv; ++v) {
    const float a = std::atan2(leg.mesh.z[v], leg.mesh.x[v]);
    tangent.insert(tangent.end(), {-std::sin(a), 0.0f, std::cos(a), v % 2 ? 1.0f : -1.0f});
    color.insert(color.end(), {leg.mesh.y[v], 0.5f, 1.0f - leg.mesh.y[v], 1.0f});
    id.push_back(leg.mesh.y[v] > 0.5f ? 7.0f : 3.0f);
    delta.insert(delta.end(), {0.0f, 0.0f, 0.05f * leg.mesh.y[v]});
  }
  p.attributes["TANGENT"] = test::add_accessor(&m, tangent, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
  p.attributes["COLOR_0"] = test::add_accessor(&m, color, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true);
  p.attributes["_ID"] = test::add_accessor(&m, id, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false);
  p.targets.push_back({{"POSITION", test::add_accessor(&m, delta, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, false)}});
  m.meshes[0].weights = {0.0};
  const tinygltf::Model out = bake(m, "attributes", {"--ratio", "0.25"});
  const tinygltf::Primitive& q = out.meshes[0].primitives[0];
  const size_t out_nv = out.accessors[size_t(q.attributes.at("POSITION"))].count;
  const std::vector<float> t = test::accessor_values(out, q.attributes.at("TANGENT"));
  for (size_t v = 0; v < out_nv; ++v) {
    CHECK(std::sqrt(t[v * 4] * t[v * 4] + t[v * 4 + 1] * t[v * 4 + 1] + t[v * 4 + 2] * t[v * 4 + 2]) == Approx(1.0).margin(1e-5));
    CHECK(std::fabs(t[v * 4 + 3]) == 1.0f);
  }
  CHECK(out.accessors[size_t(q.attributes.at("COLOR_0"))].count == out_nv);
  const tinygltf::Accessor& ida = out.accessors[size_t(q.attributes.at("_ID"))];
  CHECK(ida.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  for (float v : test::accessor_values(out, q.attributes.at("_ID"))) CHECK((v == 3.0f || v == 7.0f));
  REQUIRE(q.targets.size() == 1);
  const tinygltf::Accessor& ta = out.accessors[size_t(q.targets[0].at("POSITION"))];
  CHECK(ta.count == out_nv);
  CHECK(ta.minValues.size() == 3);
  CHECK(out.meshes[0].weights.size() == 1);
  // The morph delta still follows the surface: 0.05 * y at each output vertex (to within what
  // interpolating along the edge gives when the optimal position lies off the edge).
  const std::vector<float> pos = test::accessor_values(out, q.attributes.at("POSITION"));
  const std::vector<float> d = test::accessor_values(out, q.targets[0].at("POSITION"));
  for (size_t v = 0; v < out_nv; ++v) CHECK(d[v * 3 + 2] == Approx(0.05f * pos[v * 3 + 1]).margin(1e-3));
}

TEST_CASE("Several skins in one file: each mesh keeps its own skin", "[tools][gltf][import]") {
  tinygltf::Model m = rig_model(make_figure(FigureOptions{24, 1}));
  test::merge_models(&m, rig_model(make_leg()));
  REQUIRE(m.skins.size() == 2);
  nlohmann::json r;
  const tinygltf::Model out = bake(m, "two_skins", {"--ratio", "0.2"}, &r);
  CHECK(out.skins.size() == 2);
  CHECK(out.skins[1].joints == m.skins[1].joints);
  REQUIRE(r["meshes"].size() == 2);
  for (const auto& mesh : r["meshes"]) {
    CHECK(mesh["skinned"] == true);
    CHECK(mesh["reached_target"] == true);
  }
  // The leg's joints index the leg's skin (2 joints), not the figure's.
  const std::vector<float> j = test::accessor_values(out, attr(out, 1, "JOINTS_0"));
  for (float x : j) CHECK(x < 2.0f);
  for (size_t i = 0; i < m.nodes.size(); ++i) CHECK(out.nodes[i].skin == m.nodes[i].skin);
}

TEST_CASE("Primitives of one skinned mesh keep their materials and meet without cracks", "[tools][gltf][import]") {
  tinygltf::Model m = rig_model(make_figure(FigureOptions{32, 1}));
  // Split the primitive into left and right halves that share the vertex accessors.
  tinygltf::Primitive whole = m.meshes[0].primitives[0];
  const std::vector<float> idx = test::accessor_values(m, whole.indices);
  const std::vector<float> pos = test::accessor_values(m, whole.attributes.at("POSITION"));
  std::vector<float> left, right;
  for (size_t t = 0; t < idx.size() / 3; ++t) {
    float cx = 0;
    for (int k = 0; k < 3; ++k) cx += pos[size_t(idx[t * 3 + size_t(k)]) * 3];
    std::vector<float>& side = cx < 0 ? left : right;
    for (int k = 0; k < 3; ++k) side.push_back(idx[t * 3 + size_t(k)]);
  }
  tinygltf::Material second = m.materials[0];
  second.name = "second";
  m.materials.push_back(second);
  tinygltf::Primitive a = whole, b = whole;
  a.indices = test::add_accessor(&m, left, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, false);
  b.indices = test::add_accessor(&m, right, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, false);
  b.material = 1;
  m.meshes[0].primitives = {a, b};
  nlohmann::json r;
  const tinygltf::Model out = bake(m, "two_primitives", {"--ratio", "0.1"}, &r);
  REQUIRE(out.meshes[0].primitives.size() == 2);
  CHECK(out.meshes[0].primitives[0].material == 0);
  CHECK(out.meshes[0].primitives[1].material == 1);
  CHECK(r["meshes"][0]["reached_target"] == true);
  // Every open edge of one primitive is an open edge of the other: the halves still meet.
  std::set<std::pair<std::vector<float>, std::vector<float>>> open[2];
  for (int p = 0; p < 2; ++p) {
    const tinygltf::Primitive& q = out.meshes[0].primitives[size_t(p)];
    const std::vector<float> oi = test::accessor_values(out, q.indices);
    const std::vector<float> op = test::accessor_values(out, q.attributes.at("POSITION"));
    std::map<std::pair<std::vector<float>, std::vector<float>>, int> uses;
    for (size_t t = 0; t < oi.size() / 3; ++t)
      for (int k = 0; k < 3; ++k) {
        const size_t i0 = size_t(oi[t * 3 + size_t(k)]), i1 = size_t(oi[t * 3 + size_t((k + 1) % 3)]);
        std::vector<float> e0(op.begin() + long(i0 * 3), op.begin() + long(i0 * 3 + 3));
        std::vector<float> e1(op.begin() + long(i1 * 3), op.begin() + long(i1 * 3 + 3));
        if (e1 < e0) std::swap(e0, e1);
        ++uses[{e0, e1}];
      }
    for (const auto& kv : uses)
      if (kv.second == 1) open[p].insert(kv.first);
  }
  CHECK(!open[0].empty());
  CHECK(open[0] == open[1]);
}

TEST_CASE("Flat-shaded primitives simplify and get per-face normals back", "[tools][gltf][import]") {
  // The leg, unwelded into three vertices per triangle with face normals: every point has as
  // many wedges as faces, which would lock it.
  tinygltf::Model m = rig_model(make_leg());
  test::expand_indices(&m);
  tinygltf::Primitive& p = m.meshes[0].primitives[0];
  const std::vector<float> pos = test::accessor_values(m, p.attributes["POSITION"]);
  std::vector<float> normals;
  for (size_t t = 0; t < pos.size() / 9; ++t) {
    const float* a = &pos[t * 9];
    const float e1[3] = {a[3] - a[0], a[4] - a[1], a[5] - a[2]}, e2[3] = {a[6] - a[0], a[7] - a[1], a[8] - a[2]};
    float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; ++k) normals.insert(normals.end(), {n[0] / len, n[1] / len, n[2] / len});
  }
  p.attributes["NORMAL"] = test::add_accessor(&m, normals, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
  nlohmann::json r;
  const tinygltf::Model out = bake(m, "flat", {"--ratio", "0.25"}, &r);
  CHECK(r["meshes"][0]["reached_target"] == true);
  const tinygltf::Primitive& q = out.meshes[0].primitives[0];
  const std::vector<float> op = test::accessor_values(out, q.attributes.at("POSITION"));
  const std::vector<float> on = test::accessor_values(out, q.attributes.at("NORMAL"));
  const std::vector<float> oi = test::accessor_values(out, q.indices);
  REQUIRE(oi.size() == size_t(r["triangles"]["after"].get<int>()) * 3);
  for (size_t t = 0; t < oi.size() / 3; ++t) {
    const size_t v0 = size_t(oi[t * 3]), v1 = size_t(oi[t * 3 + 1]), v2 = size_t(oi[t * 3 + 2]);
    const float e1[3] = {op[v1 * 3] - op[v0 * 3], op[v1 * 3 + 1] - op[v0 * 3 + 1], op[v1 * 3 + 2] - op[v0 * 3 + 2]};
    const float e2[3] = {op[v2 * 3] - op[v0 * 3], op[v2 * 3 + 1] - op[v0 * 3 + 1], op[v2 * 3 + 2] - op[v0 * 3 + 2]};
    float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (size_t v : {v0, v1, v2})  // each corner carries its own face's normal
      CHECK((on[v * 3] * n[0] + on[v * 3 + 1] * n[1] + on[v * 3 + 2] * n[2]) / len == Approx(1.0).margin(1e-4));
  }
}

namespace {

// The model's skin 0 inverse bind matrices replaced by `m` (16 floats per joint) in a new accessor.
void set_inverse_binds(tinygltf::Model* model, const std::vector<float>& m) {
  model->skins[0].inverseBindMatrices =
      test::add_accessor(model, m, TINYGLTF_TYPE_MAT4, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
}

// Vertices of mesh 0 primitive 0 with a weight above zero on skin joint `joint`, counted from the
// file's own JOINTS_0/WEIGHTS_0.
size_t vertices_weighted_to(const tinygltf::Model& model, uint32_t joint) {
  const auto& attrs = model.meshes[0].primitives[0].attributes;
  const std::vector<float> j = test::accessor_values(model, attrs.at("JOINTS_0"));
  const std::vector<float> w = test::accessor_values(model, attrs.at("WEIGHTS_0"));
  size_t n = 0;
  for (size_t v = 0; v < j.size() / 4; ++v) {
    bool uses = false;
    for (size_t k = 0; k < 4; ++k) uses |= w[v * 4 + k] > 0 && uint32_t(j[v * 4 + k]) == joint;
    n += uses;
  }
  return n;
}

}  // namespace

TEST_CASE("A singular inverse bind matrix: an error naming the joint and its vertices when used, else a warning",
          "[tools][gltf][import][singular]") {
  tinygltf::Model leg = rig_model(make_leg());
  const std::vector<float> ibm = test::accessor_values(leg, leg.skins[0].inverseBindMatrices);
  REQUIRE(ibm.size() == 32);
  REQUIRE(leg.nodes[size_t(leg.skins[0].joints[1])].name == "Shin");

  SECTION("a joint that vertices use") {
    std::vector<float> m = ibm;
    std::fill(m.begin() + 16, m.end(), 0.0f);  // the shin's matrix: all zero
    set_inverse_binds(&leg, m);
    const size_t used = vertices_weighted_to(leg, 1);
    const size_t total = leg.accessors[size_t(leg.meshes[0].primitives[0].attributes.at("POSITION"))].count;
    REQUIRE(used > 0);
    REQUIRE(used < total);  // the thigh's vertices do not count
    ImportedScene scene;
    std::string error;
    REQUIRE_FALSE(import_scene(leg, &scene, &error));
    CAPTURE(error);
    CHECK(error.find("'Shin'") != std::string::npos);
    CHECK(error.find("singular") != std::string::npos);
    CHECK(error.find(" " + std::to_string(used) + " vertices") != std::string::npos);
  }

  SECTION("a zero-scale helper joint no vertex uses") {
    tinygltf::Node helper;
    helper.name = "Helper";
    helper.translation = {0.0, -0.25, 0.0};
    helper.scale = {0.0, 0.0, 0.0};
    leg.nodes.push_back(helper);
    const int shin = leg.skins[0].joints[1], helper_node = int(leg.nodes.size() - 1);
    leg.nodes[size_t(shin)].children.push_back(helper_node);
    leg.skins[0].joints.push_back(helper_node);
    std::vector<float> m = ibm;
    m.resize(48, 0.0f);
    set_inverse_binds(&leg, m);
    REQUIRE(vertices_weighted_to(leg, 2) == 0);

    ImportedScene scene;
    std::string error;
    REQUIRE(import_scene(leg, &scene, &error));
    size_t warned = 0;
    for (const std::string& w : scene.warnings)
      warned += w.find("'Helper'") != std::string::npos && w.find("singular") != std::string::npos;
    CHECK(warned == 1);
    // The other joints keep their matrices; the helper's stand-in is its parent's bind transform
    // moved by its rest translation (its zero scale cannot be inverted), so it is invertible.
    const Skin& skin = scene.skeleton.skins[0];
    for (size_t j = 0; j < 2; ++j) {
      float col[16];
      skin.inverse_bind[j].to_column_major(col);
      for (int k = 0; k < 16; ++k) CHECK(col[k] == Approx(ibm[j * 16 + size_t(k)]).margin(1e-6));
    }
    bool invertible = false;
    inverse(skin.inverse_bind[2], &invertible);
    CHECK(invertible);
    const Affine3& shin_bind = scene.skeleton.bind_global(size_t(shin));
    const Affine3& helper_bind = scene.skeleton.bind_global(size_t(helper_node));
    for (int i = 0; i < 3; ++i)
      CHECK(helper_bind.m[i][3] == Approx(shin_bind.m[i][1] * -0.25 + shin_bind.m[i][3]).margin(1e-9));

    // The bake succeeds and writes the file's own (singular) matrix back, unchanged.
    const tinygltf::Model out = bake(leg, "singular_helper", {"--ratio", "0.5"});
    REQUIRE(out.skins.size() == 1);
    REQUIRE(out.skins[0].joints.size() == 3);
    const std::vector<float> written = test::accessor_values(out, out.skins[0].inverseBindMatrices);
    REQUIRE(written.size() == 48);
    for (size_t k = 0; k < 48; ++k) CHECK(written[k] == Approx(m[k]).margin(1e-6));
  }
}

TEST_CASE("A .glb cut to its first megabyte is reported as cut short, with the header's length and the file's size",
          "[tools][gltf][import]") {
  const std::string dir = test::temp_dir("import_cut_glb");
  const std::string full = test::read_file(test::write_figure(dir, 96));
  constexpr size_t kCut = size_t(1) << 20;
  REQUIRE(full.size() > kCut);
  uint32_t header_length = 0;
  std::memcpy(&header_length, full.data() + 8, 4);
  REQUIRE(header_length == full.size());
  test::write_file(dir + "/cut.glb", full.substr(0, kCut));
  std::string output;
  CHECK(test::run_poselod({"bake", dir + "/cut.glb", "-o", dir + "/out.glb", "--quiet"}, &output) == 1);
  CAPTURE(output);
  CHECK(output.find("cut short") != std::string::npos);
  CHECK(output.find(" " + std::to_string(full.size()) + " bytes") != std::string::npos);
  CHECK(output.find(" " + std::to_string(kCut) + " bytes") != std::string::npos);
  CHECK_FALSE(test::file_exists(dir + "/out.glb"));
}

TEST_CASE("KHR_mesh_quantization: normalized short positions are read as the values they encode",
          "[tools][gltf][import]") {
  tinygltf::Model leg = rig_model(make_leg());
  leg.extensionsUsed.push_back("KHR_mesh_quantization");
  leg.extensionsRequired.push_back("KHR_mesh_quantization");
  int& position = leg.meshes[0].primitives[0].attributes["POSITION"];
  const std::vector<float> original = test::accessor_values(leg, position);
  // Signed normalized shorts, four to an element (vertex attributes are 4-byte aligned).
  std::vector<unsigned char>& bytes = leg.buffers[0].data;
  while (bytes.size() % 4) bytes.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = bytes.size();
  view.byteStride = 8;
  for (size_t i = 0; i < original.size(); ++i) {
    REQUIRE(std::fabs(original[i]) <= 1.0f);
    const int16_t q = int16_t(std::lround(double(original[i]) * 32767.0));
    bytes.push_back(uint8_t(uint16_t(q) & 0xff));
    bytes.push_back(uint8_t(uint16_t(q) >> 8));
    if (i % 3 == 2) bytes.insert(bytes.end(), 2, 0);
  }
  view.byteLength = bytes.size() - view.byteOffset;
  leg.bufferViews.push_back(view);
  tinygltf::Accessor a = leg.accessors[size_t(position)];
  a.bufferView = int(leg.bufferViews.size() - 1);
  a.byteOffset = 0;
  a.componentType = TINYGLTF_COMPONENT_TYPE_SHORT;
  a.normalized = true;
  leg.accessors.push_back(a);
  position = int(leg.accessors.size() - 1);

  // Through the file, as a bake reads it.
  const std::string dir = test::temp_dir("import_quantized");
  std::string error;
  REQUIRE(save_gltf(leg, dir + "/in.glb", &error));
  tinygltf::Model loaded;
  std::vector<std::string> warnings;
  REQUIRE(load_gltf(dir + "/in.glb", &loaded, &error, &warnings));
  ImportedScene scene;
  REQUIRE(import_scene(loaded, &scene, &error));
  const SkinnedMesh& g = scene.meshes[0].geometry;
  REQUIRE(g.vertex_count() * 3 == original.size());
  for (size_t v = 0; v < g.vertex_count(); ++v) {
    CHECK(g.x[v] == Approx(original[v * 3]).margin(0.6 / 32767.0));
    CHECK(g.y[v] == Approx(original[v * 3 + 1]).margin(0.6 / 32767.0));
    CHECK(g.z[v] == Approx(original[v * 3 + 2]).margin(0.6 / 32767.0));
  }
  // Required extensions it carries stay required in the output.
  const tinygltf::Model out = bake(loaded, "quantized", {"--ratio", "0.5"});
  CHECK(std::count(out.extensionsRequired.begin(), out.extensionsRequired.end(), "KHR_mesh_quantization") == 1);
}

TEST_CASE("Messages quote input text as printable text", "[tools][gltf][import]") {
  // Printable ASCII and well-formed UTF-8 stay; control characters, C1 controls, stray and
  // overlong bytes become \xNN; the result is one line and unchanged by a second pass.
  CHECK(printable_text("Thigh.L") == "Thigh.L");
  CHECK(printable_text("Oberschenkel \xc3\xbc \xe6\x97\xa5") == "Oberschenkel \xc3\xbc \xe6\x97\xa5");
  CHECK(printable_text("a\nb\tc\x1b[2J") == "a\\x0ab\\x09c\\x1b[2J");
  CHECK(printable_text("\xff\xfe") == "\\xff\\xfe");
  CHECK(printable_text("\xc2\x85") == "\\xc2\\x85");          // U+0085, a C1 control
  CHECK(printable_text("\xc0\xaf") == "\\xc0\\xaf");          // an overlong '/'
  CHECK(printable_text("\xed\xa0\x80") == "\\xed\\xa0\\x80");  // a surrogate
  CHECK(printable_text("\xe6\x97") == "\\xe6\\x97");          // a sequence cut short
  CHECK(printable_text(std::string(100, 'x'), 10) == std::string(10, 'x') + "...");
  std::string bytes;
  for (int i = 0; i < 4096; ++i) bytes += char((i * 131 + 7) & 0xff);
  const std::string once = printable_text(bytes);
  CHECK(printable_text(once) == once);
  for (char c : once) CHECK((static_cast<unsigned char>(c) >= 0x20 && c != 0x7f));

  // A name from the file in an import error.
  tinygltf::Model leg = rig_model(make_leg());
  leg.meshes[0].name = "leg\nwarning: injected";
  std::vector<float> pos = test::accessor_values(leg, leg.meshes[0].primitives[0].attributes["POSITION"]);
  pos[4] = std::nanf("");
  leg.meshes[0].primitives[0].attributes["POSITION"] =
      test::add_accessor(&leg, pos, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
  ImportedScene scene;
  std::string error;
  REQUIRE_FALSE(import_scene(leg, &scene, &error));
  CHECK(error.find('\n') == std::string::npos);
  CHECK(error.find("'leg\\x0awarning: injected'") != std::string::npos);
}
