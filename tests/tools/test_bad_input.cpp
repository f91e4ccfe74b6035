// SPDX-License-Identifier: MIT
// Each bad input gives a one-line error naming the problem, exit code 1, and no output file;
// an output file that was there before stays as it was.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <algorithm>
#include <cstdlib>
#include <functional>

#include "gltf/gltf_io.h"
#include "procedural/procedural_gltf.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

tinygltf::Model leg_model() {
  tinygltf::Model m;
  std::string error;
  LegOptions o;
  o.rings = 6;
  o.segments = 6;
  REQUIRE(rig_to_gltf(make_leg(o), &m, &error));
  return m;
}

unsigned char* element(tinygltf::Model& m, int accessor, size_t index) {
  const tinygltf::Accessor& a = m.accessors[size_t(accessor)];
  const tinygltf::BufferView& v = m.bufferViews[size_t(a.bufferView)];
  const size_t size = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType)) *
                             tinygltf::GetNumComponentsInType(uint32_t(a.type)));
  return m.buffers[size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset + index * size;
}

int attribute(const tinygltf::Model& m, const char* name) { return m.meshes[0].primitives[0].attributes.at(name); }

struct Case {
  const char* name;
  const char* expect;  // a word the error must contain
  std::function<void(const std::string& path)> make;
};

void save(tinygltf::Model& m, const std::string& path) {
  std::string error;
  REQUIRE(save_gltf(m, path, &error));
}

}  // namespace

TEST_CASE("Bad input gives a clear error and leaves no output", "[tools][bad-input]") {
  const std::vector<Case> cases = {
      {"missing file", "cannot open", [](const std::string&) {}},
      {"not gltf", "not a readable glTF", [](const std::string& p) { test::write_file(p, "hello, I am not a model\n"); }},
      {"truncated glb", "not a readable glTF",
       [](const std::string& p) {
         auto m = leg_model();
         save(m, p);
         const std::string bytes = test::read_file(p);
         test::write_file(p, bytes.substr(0, bytes.size() / 2));
       }},
      {"no triangles", "no triangles",
       [](const std::string& p) {
         auto m = leg_model();
         m.meshes[0].primitives[0].mode = TINYGLTF_MODE_POINTS;
         save(m, p);
       }},
      {"index out of range", "out of range",
       [](const std::string& p) {
         auto m = leg_model();
         const int idx = m.meshes[0].primitives[0].indices;
         const uint16_t big = 60000;
         std::memcpy(element(m, idx, 5), &big, 2);
         save(m, p);
       }},
      {"NaN position", "NaN",
       [](const std::string& p) {
         auto m = leg_model();
         const float nan = std::nanf("");
         std::memcpy(element(m, attribute(m, "POSITION"), 3) + 4, &nan, 4);
         save(m, p);
       }},
      {"infinite position", "infinite",
       [](const std::string& p) {
         auto m = leg_model();
         const float inf = HUGE_VALF;
         std::memcpy(element(m, attribute(m, "POSITION"), 2), &inf, 4);
         save(m, p);
       }},
      {"all-zero weights", "all-zero",
       [](const std::string& p) {
         auto m = leg_model();
         std::memset(element(m, attribute(m, "WEIGHTS_0"), 4), 0, 16);
         save(m, p);
       }},
      {"negative weight", "negative",
       [](const std::string& p) {
         auto m = leg_model();
         const float w = -0.5f;
         std::memcpy(element(m, attribute(m, "WEIGHTS_0"), 4) + 4, &w, 4);
         save(m, p);
       }},
      {"joint past the skin", "joint",
       [](const std::string& p) {
         auto m = leg_model();
         unsigned char* j = element(m, attribute(m, "JOINTS_0"), 7);
         j[0] = 9;  // the skin has 2 joints; slot 0 carries weight
         save(m, p);
       }},
      {"skin joint outside the scene", "not in the scene",
       [](const std::string& p) {
         auto m = leg_model();
         auto& roots = m.scenes[0].nodes;
         roots.erase(roots.begin());  // drop the joint hierarchy, keep the mesh node
         save(m, p);
       }},
      {"draco", "KHR_draco_mesh_compression",
       [](const std::string& p) {
         auto m = leg_model();
         m.extensionsUsed.push_back("KHR_draco_mesh_compression");
         m.extensionsRequired.push_back("KHR_draco_mesh_compression");
         save(m, p);
       }},
      {"meshopt", "EXT_meshopt_compression",
       [](const std::string& p) {
         auto m = leg_model();
         m.extensionsUsed.push_back("EXT_meshopt_compression");
         save(m, p);
       }},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const std::string dir = test::temp_dir(std::string("bad_") + std::to_string(&c - cases.data()));
    const std::string in = dir + "/in.glb";
    c.make(in);
    // A fresh output must not appear; an existing one must stay untouched.
    std::string output;
    CHECK(test::run_poselod({"bake", in, "-o", dir + "/out.glb"}, &output) == 1);
    CHECK(output.find("poselod: error: ") == 0);
    CHECK(output.find(c.expect) != std::string::npos);
    CHECK(std::count(output.begin(), output.end(), '\n') == 1);
    CHECK_FALSE(test::file_exists(dir + "/out.glb"));
    test::write_file(dir + "/old.glb", "previous output");
    CHECK(test::run_poselod({"bake", in, "-o", dir + "/old.glb", "--quiet"}, &output) == 1);
    CHECK(test::read_file(dir + "/old.glb") == "previous output");
    for (const std::string& f : test::list_dir(dir)) CHECK((f == "in.glb" || f == "old.glb"));  // no temp files
  }
}

TEST_CASE("External resources outside the input folder are refused", "[tools][bad-input]") {
  const std::string dir = test::temp_dir("bad_traversal");
  const std::string inner = dir + "/inner";
  test::write_file(dir + "/secret.bin", std::string(1024, 'x'));
  std::system(("mkdir -p '" + inner + "'").c_str());
  test::write_file(inner + "/in.gltf",
                   R"({"asset":{"version":"2.0"},"buffers":[{"uri":"../secret.bin","byteLength":1024}]})");
  std::string output;
  CHECK(test::run_poselod({"bake", inner + "/in.gltf", "-o", inner + "/out.glb"}, &output) == 1);
  CHECK(output.find("outside the input file's folder") != std::string::npos);
  CHECK_FALSE(test::file_exists(inner + "/out.glb"));
}
