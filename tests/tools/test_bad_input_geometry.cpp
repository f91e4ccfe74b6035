// SPDX-License-Identifier: MIT
// The bad-input matrix (test_bad_input_matrix.cpp runs it): the cases of accessors and buffer
// views, primitive modes, positions and topology.
#include <nlohmann/json.hpp>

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

// Replaces the primitive's indices by `indices` (32-bit).
void set_indices(Glb& g, const std::vector<uint32_t>& indices) {
  prim(g)["indices"] = add_accessor(g, raw(indices), 5125, "SCALAR", indices.size());
}

std::vector<uint32_t> indices_of(Glb& g) {
  const int a = prim(g)["indices"].get<int>();
  const int type = accessor(g, a)["componentType"].get<int>();
  const size_t count = accessor(g, a)["count"].get<size_t>();
  const size_t size = type == 5121 ? 1 : type == 5123 ? 2 : 4;
  std::vector<uint32_t> out(count);
  for (size_t i = 0; i < count; ++i) {
    uint32_t v = 0;
    std::memcpy(&v, g.bin.data() + element_at(g, a, i, size), size);
    out[i] = v;
  }
  return out;
}

}  // namespace

std::vector<Case> geometry_cases() {
  return {
    // --- accessors and buffer views
    {"accessor runs past its buffer view", "runs past the end",
     edited([](Glb& g) { accessor(g, attribute(g, "POSITION"))["count"] = vertex_count(g) + 1000; })},
    {"buffer view runs past its buffer", "runs past the end of its buffer",
     edited([](Glb& g) { view_of(g, attribute(g, "POSITION"))["byteLength"] = g.bin.size() * 4; })},
    {"accessor refers to a missing buffer view", "buffer view 99, which does not exist",
     edited([](Glb& g) { accessor(g, attribute(g, "POSITION"))["bufferView"] = 99; })},
    {"POSITION as VEC2", "not allowed",
     edited([](Glb& g) { accessor(g, attribute(g, "POSITION"))["type"] = "VEC2"; })},
    {"float indices", "unsigned integer",
     edited([](Glb& g) { accessor(g, prim(g)["indices"].get<int>())["componentType"] = 5126; })},
    {"unknown component type", "unknown component type 5130",
     edited([](Glb& g) { accessor(g, attribute(g, "POSITION"))["componentType"] = 5130; })},
    {"byte stride smaller than an element", "byte stride",
     edited([](Glb& g) { view_of(g, attribute(g, "POSITION"))["byteStride"] = 4; })},
    {"byte stride not a multiple of 4", "byteStride",
     edited([](Glb& g) { view_of(g, attribute(g, "POSITION"))["byteStride"] = 14; })},
    {"count of 2^31", "impossible count",
     edited([](Glb& g) { accessor(g, attribute(g, "POSITION"))["count"] = uint64_t(1) << 31; })},
    {"count of 2^62", "impossible count",
     edited([](Glb& g) { accessor(g, attribute(g, "POSITION"))["count"] = uint64_t(1) << 62; })},
    {"index count of 2^32 - 1", "impossible count",
     edited([](Glb& g) { accessor(g, prim(g)["indices"].get<int>())["count"] = 0xffffffffu; })},
    {"accessor offset of 2^40", "runs past the end",
     edited([](Glb& g) { accessor(g, attribute(g, "POSITION"))["byteOffset"] = uint64_t(1) << 40; })},
    {"POSITION without a buffer view, 2^28 elements", "memory limit",
     edited([](Glb& g) {
       json& a = accessor(g, attribute(g, "POSITION"));
       a.erase("bufferView");
       a.erase("byteOffset");
       a["count"] = uint64_t(1) << 28;
     })},
    {"sparse index out of range", "sparse",
     edited([](Glb& g) {
       const uint32_t nv = vertex_count(g);
       const int iv = add_view(g, raw(std::vector<uint32_t>{nv + 5}));
       const int vv = add_view(g, raw(std::vector<float>{1, 2, 3}));
       accessor(g, attribute(g, "POSITION"))["sparse"] = {
           {"count", 1}, {"indices", {{"bufferView", iv}, {"componentType", 5125}}}, {"values", {{"bufferView", vv}}}};
     })},
    {"index out of range", "out of range",
     edited([](Glb& g) {
       std::vector<uint32_t> idx = indices_of(g);
       idx[5] = vertex_count(g) + 12;
       set_indices(g, idx);
     })},
    {"index count not a multiple of 3", "multiple of 3",
     edited([](Glb& g) {
       std::vector<uint32_t> idx = indices_of(g);
       idx.pop_back();
       set_indices(g, idx);
     })},
    {"image refers to a missing buffer view", "bufferView \"77\" not found",
     edited([](Glb& g) { g.doc["images"] = json::array({{{"bufferView", 77}, {"mimeType", "image/png"}}}); })},
    {"image buffer view whose offset + length wraps around 2^64", "runs past the end of its buffer",
     edited([](Glb& g) {
       g.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", ~uint64_t(0) - 15}, {"byteLength", 32}});
       g.doc["images"] = json::array({{{"bufferView", g.doc["bufferViews"].size() - 1}, {"mimeType", "image/png"}}});
     })},
    // --- primitive modes
    {"points", "no triangles", edited([](Glb& g) { prim(g)["mode"] = 0; })},
    {"lines", "no triangles", edited([](Glb& g) { prim(g)["mode"] = 1; })},
    {"line loop", "no triangles", edited([](Glb& g) { prim(g)["mode"] = 2; })},
    {"line strip", "no triangles", edited([](Glb& g) { prim(g)["mode"] = 3; })},
    {"unknown mode", "mode 9, which glTF does not define", edited([](Glb& g) { prim(g)["mode"] = 9; })},
    {"triangle strip", nullptr, edited([](Glb& g) { prim(g)["mode"] = 5; })},
    {"triangle fan", nullptr, edited([](Glb& g) { prim(g)["mode"] = 6; })},
    {"no indices at all", "count 0",
     edited([](Glb& g) {
       set_indices(g, {});
       g.doc["accessors"].back()["count"] = 0;
     })},
    // --- positions and topology
    {"NaN position", "NaN",
     edited([](Glb& g) {
       const float nan = std::nanf("");
       std::memcpy(&g.bin[element_at(g, attribute(g, "POSITION"), 3, 12) + 4], &nan, 4);
     })},
    {"infinite position", "infinite",
     edited([](Glb& g) {
       const float inf = HUGE_VALF;
       std::memcpy(&g.bin[element_at(g, attribute(g, "POSITION"), 2, 12)], &inf, 4);
     })},
    {"zero-area and duplicate faces", nullptr,
     edited([](Glb& g) {
       std::vector<uint32_t> idx = indices_of(g);
       for (size_t i = 0; i < 9; ++i) idx.push_back(idx[i]);  // three duplicate faces
       const uint32_t a = idx[0], b = idx[1], c = idx[4];
       idx.insert(idx.end(), {a, a, b, c, c, c});  // two zero-area faces
       set_indices(g, idx);
     })},
    {"non-manifold edges", nullptr,
     edited([](Glb& g) {
       std::vector<uint32_t> idx = indices_of(g);
       // A fin on every one of the first ten edges: a third triangle to a far vertex.
       const uint32_t far = vertex_count(g) - 1;
       for (size_t t = 0; t < 10; ++t) idx.insert(idx.end(), {idx[t * 3], idx[t * 3 + 1], far});
       set_indices(g, idx);
     })},
    {"isolated vertices", nullptr,
     edited([](Glb& g) {
       std::vector<uint32_t> idx = indices_of(g);
       idx.resize(idx.size() / 2);  // half the triangles: the other vertices are used by nothing
       set_indices(g, idx);
     })},
  };
}

}  // namespace matrix
}  // namespace test
}  // namespace poselod
