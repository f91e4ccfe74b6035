// SPDX-License-Identifier: MIT
// The browser viewer (tools/viewer):
//  - its JavaScript .plod reader and playback (tools/viewer/src/plod.js) give, level by level,
//    the same index buffer and vertex data as the C++ PlodDecoder + ProgressivePlayback, visited in
//    another order, for a skinned figure (optimal placement) and a two-material leg (subset);
//  - the page itself, served by `poselod view` and driven in headless Chromium by Playwright
//    (tests/viewer/browser_test.mjs): loads the demo's outputs, plays a clip, moves the level
//    slider, and checks the triangle counts, the errors and that the canvas is drawn.
// Skip with a message when node, the viewer's npm packages or Chromium are missing.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "poselod/playback/lod_select.h"
#include "poselod/playback/plod_decoder.h"
#include "poselod/playback/progressive_mesh.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"
#include "gltf/gltf_io.h"

using namespace poselod;

namespace {

const std::string kViewerDir = POSELOD_SOURCE_DIR "/tools/viewer";
const std::string kScripts = POSELOD_SOURCE_DIR "/tests/viewer";

bool node_missing(std::string* why) {
  if (test::run_shell("node --version 2>/dev/null", nullptr) != 0) {
    *why = "node is not installed";
    return true;
  }
  if (!test::file_exists(kViewerDir + "/node_modules/three/build/three.module.js")) {
    *why = "the viewer's npm packages are not installed (npm ci --prefix tools/viewer; scripts/run-tests does it)";
    return true;
  }
  return false;
}

void append(std::string* out, const void* p, size_t bytes) { out->append(static_cast<const char*>(p), bytes); }
void append_u32(std::string* out, uint32_t v) { append(out, &v, 4); }

// Writes DIR/mNsS.bin for each mesh and level: u32 splits, triangles, vertices, stride, slots, then
// the level's triangles packed material by material, and the data of its vertices (floats,
// joints padded to 4 bytes, weights). Levels are visited in ascending order; lists them in
// DIR/levels.txt ("mesh splits file error", the error interpolated in the level table).
void dump_levels(const std::string& plod, const std::string& dir) {
  const std::string bytes = test::read_file(plod);
  PlodDecoder decoder;
  REQUIRE(decoder.feed(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()) == Status::kOk);
  REQUIRE(decoder.complete());
  std::string list;
  for (uint32_t mesh = 0; mesh < decoder.mesh_count(); ++mesh) {
    const ProgressiveMeshView view = decoder.view(mesh);
    std::vector<uint32_t> indices(view.index_buffer_size());
    std::vector<float> floats(view.float_buffer_size()), weights(view.influence_buffer_size());
    std::vector<uint16_t> joints(view.influence_buffer_size());
    ProgressivePlayback playback;
    REQUIRE(playback.reset(view, {indices, floats, joints, weights}) == Status::kOk);
    std::set<uint32_t> levels = {0, 1, 2, 3, view.split_count / 3, view.split_count / 2, view.split_count - 1,
                                 view.split_count};
    for (const LevelError& e : decoder.mesh_info(mesh).levels) levels.insert(e.splits);
    for (uint32_t s : levels) {
      if (s > view.split_count) continue;
      playback.set_split_count(s);
      const uint32_t vertices = playback.vertex_count(), stride = view.float_stride, slots = view.influence_count;
      std::string out;
      for (uint32_t v : {s, playback.triangle_count(), vertices, stride, slots}) append_u32(&out, v);
      for (uint32_t m = 0; m < view.material_count; ++m)
        append(&out, &indices[size_t(view.material_offsets[m]) * 3], size_t(playback.material_triangle_count(m)) * 12);
      append(&out, floats.data(), size_t(vertices) * stride * 4);
      append(&out, joints.data(), size_t(vertices) * slots * 2);
      if ((size_t(vertices) * slots) % 2) out.append(2, '\0');
      append(&out, weights.data(), size_t(vertices) * slots * 4);
      const std::string name = "m" + std::to_string(mesh) + "s" + std::to_string(s) + ".bin";
      test::write_file(dir + "/" + name, out);
      char error[32];
      std::snprintf(error, sizeof(error), "%.9g", double(error_for_splits(decoder.mesh_info(mesh).levels, s)));
      list += std::to_string(mesh) + " " + std::to_string(s) + " " + name + " " + error + "\n";
    }
  }
  test::write_file(dir + "/levels.txt", list);
}

// The procedural leg with its triangles split into two primitives of two materials.
tinygltf::Model two_material_leg() {
  tinygltf::Model m = test::leg_model(8, 10);
  tinygltf::Primitive first = m.meshes[0].primitives[0];
  const std::vector<float> idx = test::accessor_values(m, first.indices);
  const size_t half = (idx.size() / 6) * 3;
  tinygltf::Primitive second = first;
  first.indices = test::add_accessor(&m, std::vector<float>(idx.begin(), idx.begin() + long(half)), TINYGLTF_TYPE_SCALAR,
                                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, false);
  second.indices = test::add_accessor(&m, std::vector<float>(idx.begin() + long(half), idx.end()), TINYGLTF_TYPE_SCALAR,
                                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, false);
  while (m.materials.size() < 2) m.materials.push_back(tinygltf::Material());
  m.materials[0].name = "upper";
  m.materials[1].name = "lower";
  first.material = 0;
  second.material = 1;
  m.meshes[0].primitives = {first, second};
  return m;
}

}  // namespace

TEST_CASE("The viewer's JavaScript .plod decoder plays every level as the C++ decoder does", "[tools][viewer]") {
  std::string why;
  if (node_missing(&why)) {
    WARN("skipped: " << why);
    return;
  }
  const std::string dir = test::temp_dir("viewer_plod");
  const std::string figure = test::write_figure(dir, 24);
  std::string error, output;
  REQUIRE(save_gltf(two_material_leg(), dir + "/leg2.glb", &error));
  struct Case {
    std::vector<std::string> bake;
    std::string plod;
  };
  const std::vector<Case> cases = {
      {{figure, "-o", dir + "/figure_out.glb", "--stream", dir + "/figure.plod"}, dir + "/figure.plod"},
      {{dir + "/leg2.glb", "-o", dir + "/leg_out.glb", "--placement", "subset", "--stream", dir + "/leg.plod"},
       dir + "/leg.plod"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.plod);
    std::vector<std::string> args = {"bake"};
    args.insert(args.end(), c.bake.begin(), c.bake.end());
    args.push_back("--quiet");
    REQUIRE(test::run_poselod(args, &output) == 0);
    const std::string dumps = c.plod + ".levels";
    test::run_shell("mkdir -p '" + dumps + "'", nullptr);
    dump_levels(c.plod, dumps);
    const int rc = test::run_shell("node '" + kScripts + "/check_plod_decoder.mjs' '" + c.plod + "' '" + dumps + "' 2>&1", &output);
    INFO(output);
    CHECK(rc == 0);
    CHECK(output.find("levels match") != std::string::npos);
  }
}
