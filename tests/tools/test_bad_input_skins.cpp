// SPDX-License-Identifier: MIT
// The bad-input matrix (test_bad_input_matrix.cpp runs it): the cases of skins and weights,
// animations and the node hierarchy.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "bad_input_glb.h"

namespace poselod {
namespace test {
namespace matrix {
namespace {

// The leg's inverse bind matrices as floats (16 per joint, column-major).
std::vector<float> inverse_binds(Glb& g) {
  const int a = g.doc["skins"][0]["inverseBindMatrices"].get<int>();
  const size_t count = accessor(g, a)["count"].get<size_t>();
  std::vector<float> m(count * 16);
  std::memcpy(m.data(), g.bin.data() + element_at(g, a, 0, 64), m.size() * 4);
  return m;
}

// Replaces a float accessor's data (tightly packed) by `values`, in a new buffer view.
void set_floats(Glb& g, int accessor_index, const std::vector<float>& values) {
  accessor(g, accessor_index)["bufferView"] = add_view(g, raw(values));
  accessor(g, accessor_index)["byteOffset"] = 0;
}

// Adds "Helper", a zero-scale child of the leg's last joint, to the skin, with an all-zero (singular)
// inverse bind matrix; no vertex is weighted to it.
void add_zero_scale_helper(Glb& g) {
  json& skin = g.doc["skins"][0];
  const size_t parent = skin["joints"].back().get<size_t>();
  g.doc["nodes"].push_back({{"name", "Helper"}, {"translation", {0, -0.25, 0}}, {"scale", {0, 0, 0}}});
  const size_t helper = g.doc["nodes"].size() - 1;
  g.doc["nodes"][parent]["children"].push_back(helper);
  std::vector<float> m = inverse_binds(g);
  m.resize(m.size() + 16, 0.0f);
  skin["joints"].push_back(helper);
  const int a = skin["inverseBindMatrices"].get<int>();
  set_floats(g, a, m);
  accessor(g, a)["count"] = m.size() / 16;
}

}  // namespace

std::vector<Case> skin_cases() {
  return {
    // --- skins and weights
    {"negative weight", "negative",
     edited([](Glb& g) {
       const float w = -0.5f;
       std::memcpy(&g.bin[element_at(g, attribute(g, "WEIGHTS_0"), 4, 16) + 4], &w, 4);
     })},
    {"all-zero weights", "all-zero",
     edited([](Glb& g) { std::memset(&g.bin[element_at(g, attribute(g, "WEIGHTS_0"), 4, 16)], 0, 16); })},
    {"NaN weight", "weight",
     edited([](Glb& g) {
       const float nan = std::nanf("");
       std::memcpy(&g.bin[element_at(g, attribute(g, "WEIGHTS_0"), 6, 16)], &nan, 4);
     })},
    {"weights that do not sum to one", nullptr,
     edited([](Glb& g) {
       const int a = attribute(g, "WEIGHTS_0");
       for (uint32_t v = 0; v < vertex_count(g); ++v) {
         float w[4];
         std::memcpy(w, &g.bin[element_at(g, a, v, 16)], 16);
         for (float& x : w) x *= v % 2 ? 3.0f : 0.25f;
         std::memcpy(&g.bin[element_at(g, a, v, 16)], w, 16);
       }
     })},
    {"twelve influences (three JOINTS/WEIGHTS sets)", nullptr,
     edited([](Glb& g) {
       const uint32_t nv = vertex_count(g);
       for (const char* set : {"1", "2"}) {
         std::vector<uint8_t> joints(size_t(nv) * 4, 1);
         std::vector<float> weights(size_t(nv) * 4, 0.01f);
         prim(g)["attributes"][std::string("JOINTS_") + set] = add_accessor(g, raw(joints), 5121, "VEC4", nv);
         prim(g)["attributes"][std::string("WEIGHTS_") + set] = add_accessor(g, raw(weights), 5126, "VEC4", nv);
       }
     })},
    {"joint past the skin", "joint",
     edited([](Glb& g) { g.bin[element_at(g, attribute(g, "JOINTS_0"), 7, 4)] = 9; })},
    {"JOINTS without WEIGHTS", "WEIGHTS_0", edited([](Glb& g) { prim(g)["attributes"].erase("WEIGHTS_0"); })},
    {"skin without joints", "skin 0|no joints", edited([](Glb& g) { g.doc["skins"][0]["joints"] = json::array(); })},
    {"skin joint that is not a node", "joint node 500, which does not exist", edited([](Glb& g) { g.doc["skins"][0]["joints"][0] = 500; })},
    {"skin joint outside the scene", "not in the scene",
     edited([](Glb& g) {
       json& roots = g.doc["scenes"][0]["nodes"];
       json kept = json::array();
       for (const json& r : roots)
         if (g.doc["nodes"][r.get<size_t>()].contains("mesh")) kept.push_back(r);
       roots = kept;
     })},
    {"node hierarchy with a cycle", "cycle",
     edited([](Glb& g) {
       const size_t j0 = g.doc["skins"][0]["joints"][0].get<size_t>();
       const size_t j1 = g.doc["skins"][0]["joints"][1].get<size_t>();
       g.doc["nodes"][j1]["children"].push_back(j0);
     })},
    {"zero-scale helper joint no vertex uses (singular inverse bind matrix)", nullptr, edited(add_zero_scale_helper),
     "'Helper'|singular inverse bind matrix|no vertex"},
    {"singular inverse bind matrix of a joint vertices use", "'Shin'|singular inverse bind matrix|vertices",
     edited([](Glb& g) {
       std::vector<float> m = inverse_binds(g);
       std::fill(m.begin() + 16, m.begin() + 32, 0.0f);  // joint 1, the shin
       set_floats(g, g.doc["skins"][0]["inverseBindMatrices"].get<int>(), m);
     })},
    {"inverse bind matrices too short", "inverse",
     edited([](Glb& g) {
       const int a = g.doc["skins"][0]["inverseBindMatrices"].get<int>();
       accessor(g, a)["count"] = 1;
     })},
    // --- animations
    {"animation without channels", "animation 0|no channels",
     edited([](Glb& g) { g.doc["animations"][0]["channels"] = json::array(); })},
    {"animation channel without a sampler (tinygltf drops it)", "animation 0|channel that cannot be read",
     edited([](Glb& g) { g.doc["animations"][0]["channels"][0].erase("sampler"); })},
    {"KHR_animation_pointer channel (tinygltf drops it)", "animation 0|KHR_animation_pointer",
     edited([](Glb& g) {
       g.doc["extensionsUsed"] = {"KHR_animation_pointer"};
       json channel = g.doc["animations"][0]["channels"][0];
       channel["target"] = {{"path", "pointer"},
                            {"extensions", {{"KHR_animation_pointer", {{"pointer", "/nodes/1/rotation"}}}}}};
       g.doc["animations"][0]["channels"].push_back(channel);
     })},
    {"animation sampler with fewer outputs than inputs", "input keys",
     edited([](Glb& g) {
       const int out = g.doc["animations"][0]["samplers"][0]["output"].get<int>();
       accessor(g, out)["count"] = accessor(g, out)["count"].get<size_t>() - 1;
     })},
    {"animation sampler with a missing accessor", "accessor 999 does not exist",
     edited([](Glb& g) { g.doc["animations"][0]["samplers"][0]["input"] = 999; })},
    {"animation times not increasing", "decreasing key times",
     edited([](Glb& g) {
       const int in = g.doc["animations"][0]["samplers"][0]["input"].get<int>();
       const float t = 1e6f;
       std::memcpy(&g.bin[element_at(g, in, 0, 4)], &t, 4);
     })},
    {"unused animation sampler with a missing accessor (found by the fuzzer)", "refers to accessor 999, which does not exist",
     edited([](Glb& g) {
       json sampler = g.doc["animations"][0]["samplers"][0];
       sampler["output"] = 999;
       g.doc["animations"][0]["samplers"].push_back(sampler);  // no channel uses it
     })},
    {"morph target with a missing accessor", "refers to accessor 998, which does not exist",
     edited([](Glb& g) {
       g.doc["meshes"][0]["primitives"].push_back(prim(g));
       g.doc["meshes"][0]["primitives"].back()["mode"] = 0;  // points: kept as they are
       g.doc["meshes"][0]["primitives"].back()["targets"] = json::array({{{"POSITION", 998}}});
     })},
    {"animation channel targets a missing node", "targets node 999, which does not exist",
     edited([](Glb& g) { g.doc["animations"][0]["channels"][0]["target"]["node"] = 999; })},
    {"empty node, scene, material and sampler (found by the fuzzer: written back as null)", nullptr,
     edited([](Glb& g) {
       g.doc["nodes"].push_back(json::object());
       g.doc["nodes"].push_back({{"nAme", "typo"}});  // unknown properties only
       g.doc["scenes"][0]["nodes"].push_back(g.doc["nodes"].size() - 2);
       g.doc["scenes"][0]["nodes"].push_back(g.doc["nodes"].size() - 1);
       g.doc["scenes"].push_back(json::object());
       g.doc["materials"].push_back(json::object());
       g.doc["samplers"] = json::array({json::object()});
     })},
    // --- hierarchy depth
    {"node hierarchy 100000 deep", nullptr,
     edited([](Glb& g) {
       json& nodes = g.doc["nodes"];
       json& roots = g.doc["scenes"][0]["nodes"];
       size_t mesh_node = 0;
       for (size_t i = 0; i < nodes.size(); ++i)
         if (nodes[i].contains("mesh")) mesh_node = i;
       // A chain of empty nodes above the mesh node.
       json kept = json::array();
       for (const json& r : roots)
         if (r.get<size_t>() != mesh_node) kept.push_back(r);
       size_t parent = nodes.size();
       kept.push_back(parent);
       for (size_t d = 0; d < 100000; ++d) nodes.push_back({{"children", json::array({nodes.size() + 1})}});
       nodes.back()["children"] = json::array({mesh_node});
       roots = kept;
     })},
  };
}

}  // namespace matrix
}  // namespace test
}  // namespace poselod
