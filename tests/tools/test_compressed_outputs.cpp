// SPDX-License-Identifier: MIT
// bake --quantize and --compress: KHR_mesh_quantization and EXT_meshopt_compression outputs.
// The quantized file is measured against the plain one with poselod's own reader (its skinning
// applies the inverse bind matrices that carry the position grid); the compressed file is decoded
// here with meshoptimizer's decoders, independently of the writer, and must hold exactly the
// quantized file's vertices and triangles (reordered for the codecs).
#include <catch2/catch.hpp>

#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

// A .glb's JSON and its BIN chunk, and each buffer view's bytes (EXT_meshopt_compression's
// decoded with meshoptimizer, filters applied).
struct Glb {
  nlohmann::json json;
  std::vector<unsigned char> bin;

  explicit Glb(const std::string& bytes) {
    uint32_t json_len = 0, bin_len = 0;
    REQUIRE(bytes.size() >= 20);
    std::memcpy(&json_len, bytes.data() + 12, 4);
    json = nlohmann::json::parse(bytes.substr(20, json_len));
    const size_t at = 20 + json_len;
    if (at + 8 <= bytes.size()) {
      std::memcpy(&bin_len, bytes.data() + at, 4);
      bin.assign(bytes.begin() + ptrdiff_t(at + 8), bytes.begin() + ptrdiff_t(at + 8 + bin_len));
    }
  }

  std::vector<unsigned char> view(size_t v) const {
    const nlohmann::json& bv = json["bufferViews"][v];
    if (bv.contains("extensions") && bv["extensions"].contains("EXT_meshopt_compression")) {
      const nlohmann::json& e = bv["extensions"]["EXT_meshopt_compression"];
      REQUIRE(e["buffer"] == 0);
      const size_t offset = e.value("byteOffset", 0), length = e["byteLength"], stride = e["byteStride"], count = e["count"];
      REQUIRE(offset + length <= bin.size());
      std::vector<unsigned char> out(count * stride);
      const std::string mode = e["mode"];
      int rc = -1;
      if (mode == "ATTRIBUTES") rc = meshopt_decodeVertexBuffer(out.data(), count, stride, &bin[offset], length);
      else if (mode == "TRIANGLES") rc = meshopt_decodeIndexBuffer(out.data(), count, stride, &bin[offset], length);
      REQUIRE(rc == 0);
      const std::string filter = e.value("filter", "NONE");
      if (filter == "OCTAHEDRAL") meshopt_decodeFilterOct(out.data(), count, stride);
      if (filter == "QUATERNION") meshopt_decodeFilterQuat(out.data(), count, stride);
      return out;
    }
    REQUIRE(bv.value("buffer", 0) == 0);
    const size_t offset = bv.value("byteOffset", 0), length = bv["byteLength"];
    REQUIRE(offset + length <= bin.size());
    return std::vector<unsigned char>(bin.begin() + ptrdiff_t(offset), bin.begin() + ptrdiff_t(offset + length));
  }

  // Accessor a's elements as raw bytes, `size` bytes each.
  std::vector<std::vector<unsigned char>> elements(size_t a, size_t size) const {
    const nlohmann::json& acc = json["accessors"][a];
    const size_t v = acc["bufferView"];
    const std::vector<unsigned char> data = view(v);
    const nlohmann::json& bv = json["bufferViews"][v];
    const size_t stride = bv.value("byteStride", size), offset = acc.value("byteOffset", 0), count = acc["count"];
    std::vector<std::vector<unsigned char>> out;
    for (size_t i = 0; i < count; ++i) {
      REQUIRE(offset + i * stride + size <= data.size());
      out.emplace_back(data.begin() + ptrdiff_t(offset + i * stride), data.begin() + ptrdiff_t(offset + i * stride + size));
    }
    return out;
  }
};

size_t element_size(const nlohmann::json& acc) {
  const std::map<std::string, size_t> components = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT4", 16}};
  const int type = acc["componentType"];
  const size_t cs = type == 5120 || type == 5121 ? 1 : type == 5122 || type == 5123 ? 2 : 4;
  return components.at(acc["type"]) * cs;
}

// Per mesh, its vertices (the bytes of POSITION, JOINTS_0, WEIGHTS_0 and TEXCOORD_0, which the
// two files quantize alike) and its triangles as vertex triples rotated to start at the least,
// winding kept, each list sorted.
struct Geometry {
  std::vector<std::vector<unsigned char>> vertices;
  std::vector<std::array<std::vector<unsigned char>, 3>> triangles;
  size_t normals = 0, unit_normals = 0;
};

std::vector<Geometry> geometry(const Glb& g) {
  std::vector<Geometry> out;
  for (const nlohmann::json& mesh : g.json["meshes"]) {
    Geometry geo;
    for (const nlohmann::json& p : mesh["primitives"]) {
      std::vector<std::vector<unsigned char>> key;
      for (const char* semantic : {"POSITION", "JOINTS_0", "WEIGHTS_0", "TEXCOORD_0"}) {
        if (!p["attributes"].contains(semantic)) continue;
        const size_t a = p["attributes"][semantic];
        const auto e = g.elements(a, element_size(g.json["accessors"][a]));
        if (key.empty()) key.resize(e.size());
        REQUIRE(e.size() == key.size());
        for (size_t i = 0; i < e.size(); ++i) key[i].insert(key[i].end(), e[i].begin(), e[i].end());
      }
      if (p["attributes"].contains("NORMAL")) {
        const size_t a = p["attributes"]["NORMAL"];
        REQUIRE(g.json["accessors"][a]["componentType"] == 5120);  // normalized bytes
        for (const auto& n : g.elements(a, 3)) {
          const double x = int8_t(n[0]) / 127.0, y = int8_t(n[1]) / 127.0, z = int8_t(n[2]) / 127.0;
          ++geo.normals;
          geo.unit_normals += std::fabs(std::sqrt(x * x + y * y + z * z) - 1) < 0.02;
        }
      }
      geo.vertices.insert(geo.vertices.end(), key.begin(), key.end());
      const size_t ia = p["indices"];
      const size_t is = element_size(g.json["accessors"][ia]);
      std::vector<uint32_t> idx;
      for (const auto& e : g.elements(ia, is)) {
        uint32_t i = 0;
        std::memcpy(&i, e.data(), is);
        idx.push_back(i);
      }
      for (size_t t = 0; t + 2 < idx.size(); t += 3) {
        std::array<std::vector<unsigned char>, 3> tri = {key.at(idx[t]), key.at(idx[t + 1]), key.at(idx[t + 2])};
        while (!(tri[0] <= tri[1] && tri[0] <= tri[2])) std::rotate(tri.begin(), tri.begin() + 1, tri.end());
        geo.triangles.push_back(tri);
      }
    }
    std::sort(geo.vertices.begin(), geo.vertices.end());
    std::sort(geo.triangles.begin(), geo.triangles.end());
    out.push_back(std::move(geo));
  }
  return out;
}

}  // namespace

TEST_CASE("bake --quantize and --compress write KHR_mesh_quantization and EXT_meshopt_compression", "[tools][bake][compress]") {
  const std::string dir = test::temp_dir("bake_compress");
  const std::string in = test::write_figure(dir, 24);
  std::string output;
  for (const char* form : {"plain", "quantize", "compress"}) {
    std::vector<std::string> args = {"bake", in, "-o", dir + "/" + form + ".glb", "--quiet"};
    if (std::string(form) != "plain") args.push_back(std::string("--") + form);
    REQUIRE(test::run_poselod(args, &output) == 0);
  }
  const std::string plain = test::read_file(dir + "/plain.glb"), quantized = test::read_file(dir + "/quantize.glb"),
                    compressed = test::read_file(dir + "/compress.glb");
  CHECK(quantized.size() < 0.8 * plain.size());
  CHECK(compressed.size() < 0.75 * quantized.size());
  const Glb q(quantized), c(compressed);
  CHECK(q.json["extensionsRequired"] == nlohmann::json::array({"KHR_mesh_quantization"}));
  std::vector<std::string> required = c.json["extensionsRequired"];
  std::sort(required.begin(), required.end());
  CHECK(required == std::vector<std::string>{"EXT_meshopt_compression", "KHR_mesh_quantization"});
  // The fallback buffer holds no data.
  REQUIRE(c.json["buffers"].size() == 2);
  CHECK(!c.json["buffers"][1].contains("uri"));
  CHECK(c.json["buffers"][1]["extensions"]["EXT_meshopt_compression"]["fallback"] == true);

  // The quantized file measures, in every pose, as the plain one within its 14-bit grid.
  REQUIRE(test::run_poselod({"measure", dir + "/plain.glb", dir + "/quantize.glb", "--json", dir + "/m.json"}, &output) == 0);
  const nlohmann::json m = nlohmann::json::parse(test::read_file(dir + "/m.json"));
  const double side = m["diagonal"].get<double>();  // the grid's side is at most the diagonal
  CHECK(m["aggregate"]["hausdorff_max"].get<double>() > 0);
  CHECK(m["aggregate"]["hausdorff_max"].get<double>() <= 0.87 * side / 16383);

  // The compressed file decodes to the quantized file's vertices and triangles exactly.
  const std::vector<Geometry> gq = geometry(q), gc = geometry(c);
  REQUIRE(gq.size() == gc.size());
  for (size_t k = 0; k < gq.size(); ++k) {
    CAPTURE(k);
    CHECK(gc[k].vertices.size() == gq[k].vertices.size());
    CHECK(gc[k].vertices == gq[k].vertices);
    CHECK(gc[k].triangles.size() == gq[k].triangles.size());
    CHECK(gc[k].triangles == gq[k].triangles);
    CHECK(gc[k].normals > 0);
    CHECK(gc[k].unit_normals == gc[k].normals);  // octahedral normals come back unit length
  }
  // The skin's inverse bind matrices carry the grid: the same in both files.
  const size_t ibm = q.json["skins"][0]["inverseBindMatrices"];
  CHECK(q.elements(ibm, 64) == c.elements(c.json["skins"][0]["inverseBindMatrices"].get<size_t>(), 64));
}

TEST_CASE("bake --compress keeps an LOD chain's MSFT_lod and every level", "[tools][bake][compress][lods]") {
  const std::string dir = test::temp_dir("bake_compress_lods");
  const std::string in = test::write_figure(dir, 24);
  std::string output;
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/q.glb", "--lods", "0.5,0.1", "--quantize", "--quiet"}, &output) == 0);
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/c.glb", "--lods", "0.5,0.1", "--compress", "--quiet"}, &output) == 0);
  const Glb q(test::read_file(dir + "/q.glb")), c(test::read_file(dir + "/c.glb"));
  size_t chains = 0;
  for (size_t n = 0; n < c.json["nodes"].size(); ++n) {
    const nlohmann::json& node = c.json["nodes"][n];
    if (!node.contains("extensions") || !node["extensions"].contains("MSFT_lod")) continue;
    ++chains;
    CHECK(node["extensions"]["MSFT_lod"] == q.json["nodes"][n]["extensions"]["MSFT_lod"]);
    CHECK(node["extras"]["MSFT_screencoverage"] == q.json["nodes"][n]["extras"]["MSFT_screencoverage"]);
  }
  CHECK(chains == 1);
  const std::vector<Geometry> gq = geometry(q), gc = geometry(c);
  REQUIRE(gq.size() == 3);  // LOD 0 and two levels
  REQUIRE(gc.size() == 3);
  for (size_t k = 0; k < 3; ++k) {
    CHECK(gc[k].vertices == gq[k].vertices);
    CHECK(gc[k].triangles == gq[k].triangles);
  }
  CHECK(gc[0].triangles.size() > gc[1].triangles.size());
  CHECK(gc[1].triangles.size() > gc[2].triangles.size());
}
