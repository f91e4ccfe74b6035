// SPDX-License-Identifier: MIT
#include "bad_input_glb.h"

#include <catch2/catch.hpp>

#include <cstring>

#include "gltf/gltf_io.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

namespace poselod {
namespace test {
namespace matrix {

uint32_t read_u32(const std::string& s, size_t at) {
  uint32_t v = 0;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

static void put_u32(std::string* s, uint32_t v) { s->append(reinterpret_cast<const char*>(&v), 4); }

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

size_t element_at(Glb& g, int accessor_index, size_t index, size_t element_size) {
  const json& a = accessor(g, accessor_index);
  const json& v = view_of(g, accessor_index);
  const size_t stride = v.contains("byteStride") ? v["byteStride"].get<size_t>() : element_size;
  return v.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0)) + index * stride;
}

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

uint32_t vertex_count(Glb& g) { return accessor(g, attribute(g, "POSITION"))["count"].get<uint32_t>(); }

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

}  // namespace matrix
}  // namespace test
}  // namespace poselod
