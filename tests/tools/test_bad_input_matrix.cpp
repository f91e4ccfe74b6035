// SPDX-License-Identifier: MIT
// The bad-input matrix: malformed containers, JSON, accessors, topology, skins and animations, each
// generated here from the procedural leg. Every case has a documented outcome, checked through the
// `poselod bake` command:
//  - rejected: exit code 1, one line "poselod: error: ..." containing the words that name the
//    problem, printable (no control characters, no bytes that are not UTF-8, whatever the input
//    holds), no output file (nor any temporary file) left behind, and an output that was there
//    before left as it was;
//  - accepted: the input is odd but valid; exit code 0 and a readable output with triangles (and,
//    where the case names one, a warning with the given words).
// No case may crash, hang or be killed (run_poselod returns -1 for a signal).
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "gltf/gltf_io.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;
using nlohmann::json;

namespace {

// A .glb split into its JSON and BIN chunks (the BIN chunk with its padding).
struct Glb {
  json doc;
  std::string bin;
};

uint32_t read_u32(const std::string& s, size_t at) {
  uint32_t v = 0;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

void put_u32(std::string* s, uint32_t v) { s->append(reinterpret_cast<const char*>(&v), 4); }

// The .glb container around a JSON text and a BIN chunk, with correct lengths and padding.
std::string pack(const std::string& json_text, const std::string& bin) {
  std::string j = json_text;
  while (j.size() % 4) j += ' ';
  std::string b = bin;
  while (b.size() % 4) b += '\0';
  std::string out = "glTF";
  put_u32(&out, 2);
  put_u32(&out, uint32_t(12 + 8 + j.size() + (b.empty() ? 0 : 8 + b.size())));
  put_u32(&out, uint32_t(j.size()));
  out += "JSON";
  out += j;
  if (!b.empty()) {
    put_u32(&out, uint32_t(b.size()));
    out += "BIN";
    out += '\0';
    out += b;
  }
  return out;
}

std::string pack(const Glb& g) { return pack(g.doc.dump(), g.bin); }

// The procedural leg (skinned, animated) as a .glb.
std::string leg_bytes() {
  static const std::string bytes = [] {
    std::string error;
    tinygltf::Model m = test::leg_model(6, 6);
    const std::string dir = test::temp_dir("matrix_leg");
    REQUIRE(save_gltf(m, dir + "/leg.glb", &error));
    return test::read_file(dir + "/leg.glb");
  }();
  return bytes;
}

Glb leg() {
  const std::string b = leg_bytes();
  REQUIRE(b.size() > 28);
  const uint32_t json_len = read_u32(b, 12);
  Glb g;
  g.doc = json::parse(b.substr(20, json_len));
  const size_t bin_at = 20 + json_len;
  if (b.size() >= bin_at + 8) g.bin = b.substr(bin_at + 8, read_u32(b, bin_at));
  return g;
}

json& prim(Glb& g) { return g.doc["meshes"][0]["primitives"][0]; }
int attribute(Glb& g, const char* name) { return prim(g)["attributes"][name].get<int>(); }
json& accessor(Glb& g, int i) { return g.doc["accessors"][size_t(i)]; }
json& view_of(Glb& g, int accessor_index) {
  return g.doc["bufferViews"][accessor(g, accessor_index)["bufferView"].get<size_t>()];
}

// Byte offset in the BIN chunk of element `index` of a tightly packed accessor.
size_t element_at(Glb& g, int accessor_index, size_t index, size_t element_size) {
  const json& a = accessor(g, accessor_index);
  const json& v = view_of(g, accessor_index);
  const size_t stride = v.contains("byteStride") ? v["byteStride"].get<size_t>() : element_size;
  return v.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0)) + index * stride;
}

// Appends raw bytes as a new buffer view of buffer 0; returns the view's index.
int add_view(Glb& g, const std::string& bytes) {
  while (g.bin.size() % 4) g.bin += '\0';
  const size_t offset = g.bin.size();
  g.bin += bytes;
  g.doc["buffers"][0]["byteLength"] = g.bin.size();
  g.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes.size()}});
  return int(g.doc["bufferViews"].size() - 1);
}

int add_accessor(Glb& g, const std::string& bytes, int component_type, const char* type, size_t count) {
  const int view = add_view(g, bytes);
  g.doc["accessors"].push_back({{"bufferView", view}, {"componentType", component_type}, {"type", type}, {"count", count}});
  return int(g.doc["accessors"].size() - 1);
}

template <class T>
std::string raw(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

uint32_t vertex_count(Glb& g) { return accessor(g, attribute(g, "POSITION"))["count"].get<uint32_t>(); }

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

struct Case {
  const char* name;
  // Words the one-line error must contain, separated by '|'; nullptr: the bake must succeed.
  const char* expect;
  std::function<std::string(const std::string& dir)> make;  // writes the input in dir, returns its path
  const char* warning = nullptr;  // accepted cases: words one "warning:" line must contain, '|'-separated
};

std::vector<std::string> words(const char* list) {
  std::vector<std::string> out;
  std::string w;
  for (const char* p = list; *p; ++p) {
    if (*p == '|') {
      out.push_back(w);
      w.clear();
    } else {
      w += *p;
    }
  }
  out.push_back(w);
  return out;
}

bool contains_all(const std::string& text, const char* list) {
  for (const std::string& w : words(list))
    if (text.find(w) == std::string::npos) return false;
  return true;
}

// One line of text: printable ASCII or well-formed UTF-8 (no C0 or C1 control), ending in '\n'.
bool printable_line(const std::string& s) {
  if (s.empty() || s.back() != '\n') return false;
  for (size_t i = 0; i + 1 < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      ++i;
      continue;
    }
    const size_t n = c >= 0xc2 && c < 0xe0 ? 2 : c >= 0xe0 && c < 0xf0 ? 3 : c >= 0xf0 && c < 0xf5 ? 4 : 0;
    if (n == 0 || i + n > s.size() - 1) return false;
    for (size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(s[i + k]) & 0xc0) != 0x80) return false;
    if (c == 0xc2 && static_cast<unsigned char>(s[i + 1]) < 0xa0) return false;  // C1 control
    i += n;
  }
  return true;
}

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

// Extensions listed as used and required.
void require(Glb& g, const std::vector<std::string>& extensions) {
  for (const std::string& e : extensions) {
    g.doc["extensionsUsed"].push_back(e);
    g.doc["extensionsRequired"].push_back(e);
  }
}

// Writes `bytes` as dir/in.glb.
std::function<std::string(const std::string&)> glb_file(std::function<std::string()> bytes) {
  return [bytes](const std::string& dir) {
    test::write_file(dir + "/in.glb", bytes());
    return dir + "/in.glb";
  };
}

std::function<std::string(const std::string&)> edited(std::function<void(Glb&)> edit) {
  return glb_file([edit] {
    Glb g = leg();
    edit(g);
    return pack(g);
  });
}

std::function<std::string(const std::string&)> gltf_file(const std::string& text) {
  return [text](const std::string& dir) {
    test::write_file(dir + "/in.gltf", text);
    return dir + "/in.gltf";
  };
}

const std::vector<Case>& cases() {
  static const std::vector<Case> list = {
      // --- the file
      {"missing file", "cannot open", [](const std::string& dir) { return dir + "/in.glb"; }},
      {"text file named .glb", "not a glTF file|JSON object|glTF",
       glb_file([] { return std::string("hello, I am not a model\n"); })},
      // --- the container
      {"glb cut inside its header", "cut short|has 10 bytes", glb_file([] { return leg_bytes().substr(0, 10); })},
      {"glb cut inside the JSON chunk", "cut short",
       glb_file([] { return leg_bytes().substr(0, 20 + read_u32(leg_bytes(), 12) / 2); })},
      {"glb cut inside the BIN chunk", "cut short",
       glb_file([] { return leg_bytes().substr(0, leg_bytes().size() - 64); })},
      {"the first 1000 bytes of a glb", "cut short|the file has 1000 bytes",
       glb_file([] { REQUIRE(leg_bytes().size() > 1000); return leg_bytes().substr(0, 1000); })},
      {"glb with a wrong magic", "not a glTF file",
       glb_file([] { std::string b = leg_bytes(); b[3] = 'X'; return b; })},
      {"glb version 1", "version 1 (only version 2",
       glb_file([] { std::string b = leg_bytes(); b[4] = 1; return b; })},
      {"glb total length past the file", "cut short",
       glb_file([] { std::string b = leg_bytes(); const uint32_t n = uint32_t(b.size() + 4096); std::memcpy(&b[8], &n, 4); return b; })},
      {"glb JSON chunk length past the file", "JSON chunk|runs past",
       glb_file([] { std::string b = leg_bytes(); const uint32_t n = 0x7ffffff0u; std::memcpy(&b[12], &n, 4); return b; })},
      {"glb BIN chunk shorter than its buffer", "not a readable glTF",
       glb_file([] { Glb g = leg(); g.doc["buffers"][0]["byteLength"] = g.bin.size() + 4096; return pack(g); })},
      {"empty file", "not a glTF file|empty", glb_file([] { return std::string(); })},
      {"text file named .gltf", "not a glTF file|JSON object", gltf_file("mesh: leg\nvertices: 120\n")},
      {"binary file that is neither JSON nor glb", "not a glTF file",
       glb_file([] {
         std::string b;
         for (int i = 0; i < 4096; ++i) b += char((i * 73 + 11) & 0xff);  // every byte value, control ones too
         return b;
       })},
      {"glb whose JSON chunk holds binary bytes", "invalid JSON",
       glb_file([] {
         std::string j = "{\"asset\": {\"version\": \"2.0\"}, \"x\": ";
         for (int i = 0; i < 64; ++i) j += char(0x80 + i);  // not UTF-8, not JSON
         return pack(j + "}", "");
       })},
      // --- the JSON
      {"JSON syntax error", "invalid JSON", gltf_file(R"({"asset": {"version": "2.0"}, "meshes": [)")},
      {"JSON with bytes that are not UTF-8", "invalid JSON",
       gltf_file("{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"name\": \"\xff\xfe\x1b[2J\"}]}")},
      {"JSON that is not glTF", "\"asset\"", gltf_file(R"({"hello": "world", "answer": 42})")},
      {"JSON array at the top", "not a glTF file|JSON object", gltf_file("[1, 2, 3]")},
      // --- asset version
      {"glTF 1.0", "version 1.0|2.x|gltf-pipeline",
       edited([](Glb& g) { g.doc["asset"]["version"] = "1.0"; })},
      {"glTF 3.0", "version 3.0|2.x", edited([](Glb& g) { g.doc["asset"]["version"] = "3.0"; })},
      {"asset.minVersion 2.1", "minVersion|2.1", edited([](Glb& g) { g.doc["asset"]["minVersion"] = "2.1"; })},
      {"asset.version not MAJOR.MINOR", "asset.version|MAJOR.MINOR",
       edited([](Glb& g) { g.doc["asset"]["version"] = "2.0.0"; })},
      {"asset without a version", "\"asset\"|version", edited([](Glb& g) { g.doc["asset"].erase("version"); })},
      {"glTF 2.1 that a 2.0 reader may read (no minVersion)", nullptr,
       edited([](Glb& g) { g.doc["asset"]["version"] = "2.1"; })},
      {"asset.minVersion 2.0", nullptr, edited([](Glb& g) { g.doc["asset"]["minVersion"] = "2.0"; })},
      {"glTF without meshes", "no triangles", gltf_file(R"({"asset": {"version": "2.0"}})")},
      {"JSON nested 100000 deep", "nested",
       gltf_file(R"({"asset": {"version": "2.0"}, "extras": )" + std::string(100000, '[') + std::string(100000, ']') + "}")},
      {"glb whose JSON is nested 100000 deep", "nested",
       glb_file([] {
         return pack(R"({"asset": {"version": "2.0"}, "extras": )" + std::string(100000, '[') + std::string(100000, ']') + "}",
                     "");
       })},
      {"mesh without primitives", "mesh 0|no primitives",
       edited([](Glb& g) { g.doc["meshes"][0]["primitives"] = json::array(); })},
      {"unused second mesh without primitives (was written back as null)", "mesh 1 'empty'|no primitives",
       edited([](Glb& g) { g.doc["meshes"].push_back({{"name", "empty"}, {"primitives", json::array()}}); })},
      {"mesh whose primitives member is missing", "mesh 0|no primitives",
       edited([](Glb& g) { g.doc["meshes"][0].erase("primitives"); })},
      {"primitive without attributes (tinygltf drops it)", "primitive 1|no attributes",
       edited([](Glb& g) { g.doc["meshes"][0]["primitives"].push_back({{"mode", 4}}); })},
      {"primitive without POSITION", "no triangles",
       edited([](Glb& g) { prim(g)["attributes"].erase("POSITION"); })},
      {"mesh node refers to a missing mesh", "refers to mesh 7, which does not exist",
       edited([](Glb& g) {
         for (json& n : g.doc["nodes"])
           if (n.contains("mesh")) n["mesh"] = 7;
       })},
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
      // --- extensions
      {"Draco-compressed geometry", "requires KHR_draco_mesh_compression|decompress|gltf-transform",
       edited([](Glb& g) { require(g, {"KHR_draco_mesh_compression"}); })},
      {"Draco-compressed geometry as exporters write it (accessors without buffer views)",
       "requires KHR_draco_mesh_compression|decompress|gltf-transform",
       edited([](Glb& g) {
         require(g, {"KHR_draco_mesh_compression"});
         json attributes = json::object();
         int id = 0;
         for (auto& kv : prim(g)["attributes"].items()) {
           accessor(g, kv.value().get<int>()).erase("bufferView");
           accessor(g, kv.value().get<int>()).erase("byteOffset");
           attributes[kv.key()] = id++;
         }
         accessor(g, prim(g)["indices"].get<int>()).erase("bufferView");
         prim(g)["extensions"]["KHR_draco_mesh_compression"] = {{"bufferView", add_view(g, std::string(64, '\x5a'))},
                                                                {"attributes", attributes}};
       })},
      {"meshopt-compressed buffers", "uses EXT_meshopt_compression|decompress|gltfpack",
       edited([](Glb& g) { g.doc["extensionsUsed"] = {"EXT_meshopt_compression"}; })},
      {"meshopt compression required", "requires EXT_meshopt_compression|decompress|gltfpack",
       edited([](Glb& g) { require(g, {"EXT_meshopt_compression"}); })},
      {"KHR_meshopt_compression required", "requires KHR_meshopt_compression|decompress|gltfpack",
       edited([](Glb& g) { require(g, {"KHR_meshopt_compression"}); })},
      {"required extension poselod does not implement", "EXT_poselod_unknown|does not implement",
       edited([](Glb& g) { require(g, {"KHR_texture_transform", "EXT_poselod_unknown"}); })},
      {"required extension missing from extensionsUsed", "KHR_texture_transform|extensionsUsed",
       edited([](Glb& g) { g.doc["extensionsRequired"] = {"KHR_texture_transform"}; })},
      {"extensionsRequired that is not a list of names", "extensionsRequired",
       edited([](Glb& g) { g.doc["extensionsRequired"] = {{"name", "KHR_texture_transform"}}; })},
      {"unknown extension only used, not required", nullptr,
       edited([](Glb& g) { g.doc["extensionsUsed"] = {"EXT_poselod_unknown"}; }), "EXT_poselod_unknown|kept as it is"},
      {"required material and texture extensions (carried unchanged)", nullptr,
       edited([](Glb& g) {
         require(g, {"KHR_materials_emissive_strength", "KHR_texture_transform", "KHR_materials_unlit"});
         g.doc["materials"][0]["extensions"]["KHR_materials_emissive_strength"] = {{"emissiveStrength", 4.0}};
         g.doc["materials"][0]["extensions"]["KHR_materials_unlit"] = json::object();
       })},
      {"required KHR_mesh_quantization: positions as normalized shorts, texture coordinates as normalized "
       "unsigned shorts",
       nullptr,
       edited([](Glb& g) {
         require(g, {"KHR_mesh_quantization"});
         for (const char* name : {"POSITION", "TEXCOORD_0"}) {
           const int a = attribute(g, name);
           const bool position = std::string(name) == "POSITION";
           const size_t nc = position ? 3 : 2, count = accessor(g, a)["count"].get<size_t>();
           const size_t stride = position ? 4 : 2;  // positions padded to 8 bytes: attributes are 4-aligned
           std::vector<uint16_t> q(count * stride, 0);
           for (size_t i = 0; i < count; ++i)
             for (size_t c = 0; c < nc; ++c) {
               float v = 0;
               std::memcpy(&v, g.bin.data() + element_at(g, a, i, nc * 4) + c * 4, 4);
               REQUIRE(std::fabs(v) <= 1.0f);  // the leg is 1 m long: every coordinate fits [-1, 1]
               q[i * stride + c] =
                   position ? uint16_t(int16_t(std::lround(v * 32767.0f))) : uint16_t(std::lround(v * 65535.0f));
             }
           const int view = add_view(g, raw(q));
           if (position) g.doc["bufferViews"][size_t(view)]["byteStride"] = 8;
           accessor(g, a)["bufferView"] = view;
           accessor(g, a)["byteOffset"] = 0;
           accessor(g, a)["componentType"] = position ? 5122 : 5123;
           accessor(g, a)["normalized"] = true;
         }
       })},
      // --- external resources
      {"buffer URI outside the input folder", "outside the input file's folder",
       [](const std::string& dir) {
         test::write_file(dir + "/../matrix_secret.bin", std::string(16, 'x'));
         return gltf_file(R"({"asset":{"version":"2.0"},"buffers":[{"uri":"../matrix_secret.bin","byteLength":16}]})")(dir);
       }},
      {"buffer URI as an absolute path", "not found : /etc/passwd",
       gltf_file(R"({"asset":{"version":"2.0"},"buffers":[{"uri":"/etc/passwd","byteLength":16}]})")},
      {"buffer URI to a missing file", "not a readable glTF",
       gltf_file(R"({"asset":{"version":"2.0"},"buffers":[{"uri":"missing.bin","byteLength":16}]})")},
      {"data URI that is not base64", "not a readable glTF",
       gltf_file(R"({"asset":{"version":"2.0"},"buffers":[{"uri":"data:application/octet-stream,hello there","byteLength":11}]})")},
      {"data URI with broken base64", "not a readable glTF",
       gltf_file(R"({"asset":{"version":"2.0"},"buffers":[{"uri":"data:application/octet-stream;base64,@@@@!!!!","byteLength":6}]})")},
  };
  return list;
}

}  // namespace

TEST_CASE("Bad-input matrix: every case is rejected with a named error or baked cleanly", "[tools][bad-input]") {
  size_t rejected = 0, accepted = 0;
  for (const Case& c : cases()) {
    CAPTURE(c.name);
    const std::string dir = test::temp_dir(std::string("matrix_") + std::to_string(&c - cases().data()));
    const std::string in = c.make(dir);
    std::string output;
    std::vector<std::string> args = {"bake", in, "-o", dir + "/out.glb", "--poses", "8", "--max-memory", "1G"};
    if (!c.warning) args.push_back("--quiet");
    const int code = test::run_poselod(args, &output);
    CAPTURE(output);
    REQUIRE(code >= 0);  // not killed by a signal
    if (c.expect) {
      ++rejected;
      CHECK(code == 1);
      CHECK(output.rfind("poselod: error: ", 0) == 0);
      CHECK(contains_all(output, c.expect));
      CHECK(std::count(output.begin(), output.end(), '\n') == 1);
      CHECK(printable_line(output));
      CHECK_FALSE(test::file_exists(dir + "/out.glb"));
      test::write_file(dir + "/old.glb", "previous output");
      CHECK(test::run_poselod({"bake", in, "-o", dir + "/old.glb", "--poses", "8", "--max-memory", "1G", "--quiet"}, &output) == 1);
      CHECK(test::read_file(dir + "/old.glb") == "previous output");
    } else {
      ++accepted;
      CHECK(code == 0);
      tinygltf::Model out;
      std::string error;
      REQUIRE(load_gltf(dir + "/out.glb", &out, &error, nullptr));
      size_t triangles = 0;
      for (const tinygltf::Mesh& m : out.meshes)
        for (const tinygltf::Primitive& p : m.primitives)
          if (p.indices >= 0) triangles += size_t(out.accessors[size_t(p.indices)].count) / 3;
      CHECK(triangles > 0);
      if (c.warning) {
        size_t matching = 0;
        for (size_t at = output.find("warning: "); at != std::string::npos; at = output.find("warning: ", at + 1)) {
          const size_t end = output.find('\n', at);
          const std::string line = output.substr(at, end == std::string::npos ? std::string::npos : end - at);
          if (contains_all(line, c.warning)) ++matching;
        }
        CHECK(matching == 1);
      }
    }
    for (const std::string& f : test::list_dir(dir))  // no temporary files left
      CHECK((f == "in.glb" || f == "in.gltf" || f == "out.glb" || f == "old.glb"));
  }
  INFO("rejected " << rejected << ", accepted " << accepted);
  CHECK(rejected + accepted == cases().size());
}
