// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <cmath>

#include <nlohmann/json.hpp>

#include "gltf/gltf_import.h"
#include "gltf/gltf_io.h"
#include "procedural/procedural_gltf.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

size_t triangles(const tinygltf::Model& m) {
  size_t n = 0;
  for (const auto& mesh : m.meshes)
    for (const auto& p : mesh.primitives) n += m.accessors[size_t(p.indices)].count / 3;
  return n;
}

}  // namespace

TEST_CASE("bake writes a skinned, animated glTF with the skeleton kept", "[tools][bake]") {
  const std::string dir = test::temp_dir("bake_basic");
  const std::string in = test::write_figure(dir, 40);
  std::string output;
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/out.glb", "--ratio", "0.1", "--report", dir + "/r.json"},
                            &output) == 0);
  const tinygltf::Model a = test::load_model(in), b = test::load_model(dir + "/out.glb");
  REQUIRE(a.nodes.size() == b.nodes.size());
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    CHECK(a.nodes[i].name == b.nodes[i].name);
    CHECK(a.nodes[i].children == b.nodes[i].children);
    CHECK(a.nodes[i].translation == b.nodes[i].translation);
  }
  REQUIRE(b.skins.size() == 1);
  CHECK(b.skins[0].joints == a.skins[0].joints);
  CHECK(b.animations.size() == a.animations.size());
  CHECK(b.animations[0].channels.size() == a.animations[0].channels.size());
  CHECK(b.materials.size() == a.materials.size());
  const double target = 0.1 * double(triangles(a));
  CHECK(std::fabs(double(triangles(b)) - target) <= 0.02 * target);
  // The report says what was done.
  const nlohmann::json r = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  CHECK(r["method"] == "dsd");  // the default
  CHECK(r["placement"] == "optimal");
  CHECK(r["poses"]["count"] == 32);
  CHECK(r["triangles"]["before"] == triangles(a));
  CHECK(r["triangles"]["after"] == triangles(b));
  for (const char* phase : {"load", "pose_sampling", "weld", "quadrics", "collapse", "progressive", "level_errors", "stream_encode", "write"}) CHECK(r["seconds"][phase] >= 0);
  CHECK(r["meshes"][0]["reached_target"] == true);
  CHECK(output.find("poses:") != std::string::npos);  // progress on stderr
  // --json: the same report on standard output, parseable, with nothing else there.
  {
    std::string text;
    CHECK(test::run_shell(std::string("'") + POSELOD_BIN + "' bake '" + in + "' -o '" + dir +
                              "/j.glb' --ratio 0.1 --json 2>/dev/null",
                          &text) == 0);
    const nlohmann::json jr = nlohmann::json::parse(text);
    CHECK(jr["triangles"]["after"] == r["triangles"]["after"]);
    CHECK(jr["memory"]["estimated_peak_bytes"] > 0);
    CHECK(test::read_file(dir + "/j.glb") == test::read_file(dir + "/out.glb"));
  }
  // --quiet prints nothing on success.
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/q.glb", "--ratio", "0.2", "--quiet"}, &output) == 0);
  CHECK(output.empty());
}

TEST_CASE("bake output (glTF and stream) is byte-identical for 1, 2 and 8 threads and from run to run",
          "[tools][bake][determinism]") {
  const std::string dir = test::temp_dir("bake_threads");
  const std::string in = test::write_figure(dir, 32);
  for (const char* method : {"pose", "dsd"}) {
    for (const char* placement : {"optimal", "subset"}) {
      CAPTURE(method, placement);
      std::string output;
      const std::vector<std::string> common = {"bake", in, "--ratio", "0.15", "--method", method, "--placement", placement,
                                               "--quiet"};
      auto run = [&](const std::string& name, const char* threads) {
        std::vector<std::string> args = common;
        args.insert(args.end(), {"-o", dir + "/" + name + ".glb", "--stream", dir + "/" + name + ".plod", "--threads", threads});
        REQUIRE(test::run_poselod(args, &output) == 0);
      };
      run("t1", "1");
      run("t2", "2");
      run("t2b", "2");
      run("t8", "8");
      for (const char* ext : {".glb", ".plod"}) {
        CAPTURE(ext);
        const std::string t1 = test::read_file(dir + "/t1" + ext);
        CHECK(t1.size() > 1000);
        CHECK(t1 == test::read_file(dir + "/t2" + ext));
        CHECK(t1 == test::read_file(dir + "/t2b" + ext));
        CHECK(t1 == test::read_file(dir + "/t8" + ext));
      }
    }
  }
}

TEST_CASE("bake reports falling short of the target without failing", "[tools][bake]") {
  const std::string dir = test::temp_dir("bake_short");
  const std::string in = test::write_figure(dir, 24);
  std::string output;
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/out.glb", "--ratio", "0.01", "--max-error", "0.0005",
                             "--report", dir + "/r.json"},
                            &output) == 0);
  CHECK(output.find("stopped at") != std::string::npos);
  const nlohmann::json r = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  CHECK(r["meshes"][0]["reached_target"] == false);
  CHECK(r["meshes"][0]["max_error"] <= 0.0005);
}

TEST_CASE("bake simplifies static meshes with the bind pose and keeps byte weights exact", "[tools][bake]") {
  const std::string dir = test::temp_dir("bake_static");
  tinygltf::Model model;
  std::string error;
  REQUIRE(rig_to_gltf(make_figure(FigureOptions{32, 1}), &model, &error));
  // A second, unskinned node that instances a copy of the mesh; and byte weights.
  tinygltf::Mesh copy = model.meshes[0];
  copy.name = "prop";
  copy.primitives[0].attributes.erase("JOINTS_0");
  copy.primitives[0].attributes.erase("WEIGHTS_0");
  model.meshes.push_back(copy);
  tinygltf::Node node;
  node.name = "prop";
  node.mesh = 1;
  node.translation = {2, 0, 0};
  model.nodes.push_back(node);
  model.scenes[0].nodes.push_back(int(model.nodes.size() - 1));
  tinygltf::Accessor& w = model.accessors[size_t(model.meshes[0].primitives[0].attributes["WEIGHTS_0"])];
  {
    // Rewrite the float weights as normalized unsigned bytes in a new buffer view.
    const tinygltf::BufferView& view = model.bufferViews[size_t(w.bufferView)];
    const float* f = reinterpret_cast<const float*>(model.buffers[0].data.data() + view.byteOffset + w.byteOffset);
    std::vector<unsigned char> bytes(w.count * 4);
    for (size_t i = 0; i < w.count * 4; ++i) bytes[i] = (unsigned char)std::lround(f[i] * 255.0f);
    for (size_t v = 0; v < w.count; ++v) {  // make every vertex sum to 255 exactly
      int sum = 0;
      for (int k = 0; k < 4; ++k) sum += bytes[v * 4 + size_t(k)];
      bytes[v * 4] = (unsigned char)(bytes[v * 4] + (255 - sum));
    }
    tinygltf::BufferView nv;
    nv.buffer = 0;
    nv.byteOffset = model.buffers[0].data.size();
    nv.byteLength = bytes.size();
    model.buffers[0].data.insert(model.buffers[0].data.end(), bytes.begin(), bytes.end());
    model.bufferViews.push_back(nv);
    w.bufferView = int(model.bufferViews.size() - 1);
    w.byteOffset = 0;
    w.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    w.normalized = true;
  }
  REQUIRE(save_gltf(model, dir + "/in.glb", &error));
  std::string output;
  REQUIRE(test::run_poselod({"bake", dir + "/in.glb", "-o", dir + "/out.glb", "--ratio", "0.2", "--report",
                             dir + "/r.json"},
                            &output) == 0);
  const nlohmann::json r = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  REQUIRE(r["meshes"].size() == 2);
  CHECK(r["meshes"][0]["method"] == "dsd");
  CHECK(r["meshes"][1]["method"] == "static");
  CHECK(r["meshes"][1]["skinned"] == false);
  const tinygltf::Model out = test::load_model(dir + "/out.glb");
  const tinygltf::Accessor& ow = out.accessors[size_t(out.meshes[0].primitives[0].attributes.at("WEIGHTS_0"))];
  REQUIRE(ow.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE);
  REQUIRE(ow.normalized);
  const tinygltf::BufferView& view = out.bufferViews[size_t(ow.bufferView)];
  const unsigned char* b = out.buffers[0].data.data() + view.byteOffset + ow.byteOffset;
  for (size_t v = 0; v < ow.count; ++v) CHECK(int(b[v * 4]) + b[v * 4 + 1] + b[v * 4 + 2] + b[v * 4 + 3] == 255);
  CHECK(out.meshes[1].primitives[0].attributes.count("JOINTS_0") == 0);
}

TEST_CASE("The command line explains itself and rejects bad usage", "[tools][cli]") {
  std::string output;
  CHECK(test::run_poselod({"--help"}, &output) == 0);
  CHECK(output.find("bake") != std::string::npos);
  CHECK(test::run_poselod({"bake", "--help"}, &output) == 0);
  for (const char* option : {"--ratio", "--triangles", "--max-error", "--method", "--placement", "--poses", "--seed",
                             "--sampler", "--pose-source", "--clips", "--pose-config", "--influences",
                             "--pose-flip-check", "--threads", "--report", "--quiet", "--max-memory", "--batch", "--stream",
                             "--lods", "-si"})
    CHECK(output.find(option) != std::string::npos);
  CHECK(test::run_poselod({"--version"}, &output) == 0);
  CHECK(output.find("poselod ") == 0);
  CHECK(test::run_poselod({"bake", "in.glb"}, &output) == 2);
  CHECK(output.find("-o") != std::string::npos);
  CHECK(test::run_poselod({"bake", "in.glb", "-o", "x.glb", "--ratio", "2"}, &output) == 2);
  CHECK(test::run_poselod({"bake", "in.glb", "-o", "x.glb", "--method", "magic"}, &output) == 2);
  CHECK(test::run_poselod({"bake", "in.glb", "-o", "x.glb", "--frobnicate"}, &output) == 2);
  CHECK(test::run_poselod({"frobnicate"}, &output) == 2);
  CHECK(test::run_poselod({"bake", "-i", "in.glb", "-o", "x.glb", "-si", "1.5"}, &output) == 2);
  CHECK(output.find("-si needs a number in (0, 1]") != std::string::npos);

  // gltfpack's -i and -si mean the same as the input argument and --ratio.
  const std::string dir = test::temp_dir("cli_aliases");
  const std::string in = test::write_figure(dir, 24);
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/a.glb", "--ratio", "0.2", "--method", "static", "--quiet"}, &output) == 0);
  REQUIRE(test::run_poselod({"bake", "-i", in, "-o", dir + "/b.glb", "-si", "0.2", "--method", "static", "--quiet"}, &output) ==
          0);
  CHECK(test::read_file(dir + "/a.glb") == test::read_file(dir + "/b.glb"));
}
