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
//
// The cases by topic: the file, the container, the JSON and the asset version, extensions and
// external resources here; accessors, primitive modes and topology in test_bad_input_geometry.cpp;
// skins, animations and the node hierarchy in test_bad_input_skins.cpp. The inputs they edit:
// bad_input_glb.h.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "bad_input_glb.h"
#include "gltf/gltf_io.h"
#include "support/test_support.h"

using namespace poselod;
using namespace poselod::test::matrix;

namespace {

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

// Extensions listed as used and required.
void require(Glb& g, const std::vector<std::string>& extensions) {
  for (const std::string& e : extensions) {
    g.doc["extensionsUsed"].push_back(e);
    g.doc["extensionsRequired"].push_back(e);
  }
}

// The file, the container, the JSON, the asset version and the meshes it lists.
std::vector<Case> document_cases() {
  return {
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
  };
}

// Extensions and external resources.
std::vector<Case> extension_cases() {
  return {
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
}

// Every case, in the order of the topics above (each case's folder is named by its place here).
const std::vector<Case>& cases() {
  static const std::vector<Case> list = [] {
    std::vector<Case> all;
    for (const std::vector<Case>& part : {document_cases(), geometry_cases(), skin_cases(), extension_cases()})
      all.insert(all.end(), part.begin(), part.end());
    return all;
  }();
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
